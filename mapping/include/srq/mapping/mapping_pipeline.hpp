#pragma once
// One frame of the mapping stage: preprocess -> OctoMap fusion -> visibility
// rasters (pedestrian and vehicle target heights, docs/visibility.md). Stateful: consecutive
// frames are fused by pose in one OccupancyMap.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "srq/base/errors.hpp"
#include "srq/base/grid.hpp"
#include "srq/base/point_cloud.hpp"
#include "srq/mapping/occupancy_map.hpp"
#include "srq/mapping/preprocess.hpp"
#include "srq/mapping/visibility_raster.hpp"

namespace srq::mapping {

struct MappingOptions : Validatable<MappingOptions> {
  PreprocessOptions preprocess;
  OctoMapOptions octomap;
  VisibilityOptions visibility;
  /// Compute the visibility evidence on a second thread while the OctoMap is updated and the
  /// footprint extracted (it needs only the scan and the ground), and let that thread take half
  /// of the preprocessing's range crop before: the results are identical, the frame's latency
  /// drops by the evidence's share and half the crop's (~a third on an HDL-64 frame) where a
  /// second core is free. Default true.
  bool parallel_evidence = true;

  /// Each part valid, and the parts consistent (e.g. raster height band inside the ranges): the
  /// first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Wall-clock time of each stage of processFrame() [ms]. Reading the file is NOT included (the
/// caller reads; `srq visibility` reports its read time separately).
struct MappingStageTimes {
  double preprocess_ms = 0.0;  ///< crop, ego box, transform, VoxelGrid, ground removal
  double octomap_ms = 0.0;     ///< OccupancyMap::insert
  double raster_ms = 0.0;      ///< footprint extraction, cleaning, visibility evidence
  double total_ms = 0.0;       ///< the whole processFrame()
};

struct MappingFrameResult {
  /// The pedestrian raster (target height VisibilityOptions::pedestrian_height_m): centred on the
  /// current sensor origin, map-frame axes, VisibilityOptions geometry. The raster the tools and
  /// rt/visibility publish, and the risk stage's pedestrian zones read.
  VisibilityGrid visibility;
  /// The vehicle raster (target height vehicle_height_m), same geometry; the dynamic PVS read it.
  VisibilityGrid visibility_vehicle;
  /// The scan was degenerate (fewer than degenerate_min_points returns in range, or returns in
  /// fewer than degenerate_min_azimuth_coverage of the azimuth bins): both rasters are OCCLUDED
  /// everywhere but the sensor's cell and the footprint.
  bool scan_degenerate = false;
  /// [-] fraction of azimuth bins with at least one return (before the range crop).
  double azimuth_coverage = 0.0;
  /// [points] returns in range after the ego box (the evidence of the rasters).
  std::size_t points_in_range = 0;
  /// [m, map frame z] ground elevation of this frame (see PreprocessResult).
  FloatGrid ground_elevation;
  Position3d sensor_origin_map = Position3d::Zero();  ///< [m]
  PreprocessStats preprocess;
  InsertStats octomap;
  std::size_t footprint_cells_raw = 0;    ///< obstacle cells before cleaning
  std::size_t footprint_cells_clean = 0;  ///< obstacle cells after cleaning
  std::size_t cells_occupied = 0;
  std::size_t cells_visible = 0;
  std::size_t cells_occluded = 0;
  MappingStageTimes times;
};

class MappingPipeline {
 public:
  /// @throws InvalidArgument naming the bad option if !options.IsValid()
  explicit MappingPipeline(MappingOptions options);
  ~MappingPipeline();
  MappingPipeline(MappingPipeline&& other) noexcept;
  MappingPipeline& operator=(MappingPipeline&& other) noexcept;
  MappingPipeline(const MappingPipeline&) = delete;
  MappingPipeline& operator=(const MappingPipeline&) = delete;

  /// Processes one cloud given in its own frame.
  /// @param cloud_pose_map      pose of the cloud frame in the map frame (T_map_cloud)
  /// @param sensor_origin_cloud lidar origin in the cloud frame [m] (0 for KITTI .bin; AV2: the
  ///                            up_lidar translation of the ego->sensor calibration)
  MappingFrameResult processFrame(const PointCloud& cloud, const Pose3d& cloud_pose_map,
                                  const Position3d& sensor_origin_cloud);

  const OccupancyMap& map() const { return map_; }
  const MappingOptions& options() const { return options_; }
  std::size_t framesProcessed() const { return frames_; }

 private:
  class Worker;  // the evidence and crop thread (options.parallel_evidence)

  MappingOptions options_;
  OccupancyMap map_;
  std::size_t frames_ = 0;
  std::unique_ptr<Worker> worker_;
};

/// The obstacle footprint of `map` on `geometry`: 1 where an occupied voxel's centre lies in the
/// cell and its height above the local ground (ground_elevation, or fallback_ground_z_m where
/// that is empty) is within [height_min_m, height_max_m].
std::vector<std::uint8_t> obstacleFootprint(const OccupancyMap& map, const GridGeometry& geometry,
                                            const FloatGrid& ground_elevation,
                                            double fallback_ground_z_m,
                                            const VisibilityOptions& options);

}  // namespace srq::mapping
