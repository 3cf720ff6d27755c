#pragma once
// `srq process --bag-out BAG`: per frame, the DDS perception service's outputs (the same
// conversions, services/src/dds/convert*.cpp) as ROS 2 topics without the DDS "rt/" prefix —
// /speed_limits (srq_msgs/msg/SpeedLimits), /speed_profile (srq_msgs/msg/SpeedProfile),
// /occlusion_risk (sensor_msgs/msg/Image 32FC1), /occlusion_risk/heatmap (Image rgb8, the
// heatmap.png picture), /visibility (nav_msgs/msg/OccupancyGrid) — plus the input cloud /points
// (sensor_msgs/msg/PointCloud2), the ego pose /odom (nav_msgs/msg/Odometry) and /tf_static
// (the lidar mounting), all stamped with the frame's stamp.

#include <memory>
#include <string>

#include "srq/services/frame_pipeline.hpp"
#include "srq/services/heatmap.hpp"
#include "srq/services/recording.hpp"

namespace srq::bag {

class BagWriter;

class ProcessBagOutput {
 public:
  /// Creates the bag folder (storage "sqlite3" or "mcap"). @throws IoError naming it.
  ProcessBagOutput(const std::string& folder, const std::string& storage,
                   const services::Recording& rec);
  ~ProcessBagOutput();
  ProcessBagOutput(const ProcessBagOutput&) = delete;
  ProcessBagOutput& operator=(const ProcessBagOutput&) = delete;
  ProcessBagOutput(ProcessBagOutput&&) = delete;
  ProcessBagOutput& operator=(ProcessBagOutput&&) = delete;

  /// Writes frame f's messages (frames in order, one thread).
  void writeFrame(const services::Recording& rec, const services::RecordingFrame& f,
                  const services::FrameOutput& out, const services::RgbImage& heatmap);
  /// Completes the bag (metadata.yaml).
  void close();

 private:
  std::unique_ptr<BagWriter> writer_;
  std::size_t points_ = 0, odom_ = 0, limits_ = 0, profile_ = 0, risk_ = 0, heatmap_ = 0,
              visibility_ = 0, tf_static_ = 0;
  bool wrote_static_ = false;
};

}  // namespace srq::bag
