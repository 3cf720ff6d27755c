#pragma once
// Sensor faults srq-replay injects (--fault KIND@FRAME): the input troubles a deployed service
// meets, reproducible on the bundled recordings. What the services do with each is in
// docs/sensor_faults.md; the dds tests check it.
//
//   drop@K       frame K's cloud is not published (a lost lidar frame); its ego state is
//   duplicate@K  frame K is published twice (ego state and cloud, same stamps)
//   swap@K       frames K and K+1 go out in the other order (out-of-order stamps)
//   sparse@K     frame K's cloud is cut to its first 10 points (a blocked or failing lidar)
//   half@K       frame K's cloud loses the points whose azimuth about the sensor is in [0, 180)
//                deg (the left half: a sensor with half its field of view dark)
//   stall@K[:S]  nothing is published for S seconds (default 2) before frame K; the stream then
//                resumes at its rate (stamps unchanged, unless the replay restamps)
//
// K counts published frames from 0 across loops (frame K of a 2-sweep recording looped is sweep
// K % 2).

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "srq/base/point_cloud.hpp"

namespace srq::dds {

enum class SensorFaultKind { kDrop, kDuplicate, kSwap, kSparse, kHalfAzimuth, kStall };

struct SensorFault {
  SensorFaultKind kind = SensorFaultKind::kDrop;
  std::size_t frame = 0;  ///< K: the publication slot it applies to
  double stall_s = 2.0;   ///< [s] kStall only: the pause
};

/// Parses "drop@3", "duplicate@1", "swap@2", "sparse@1", "half@1", "stall@2" or "stall@2:1.5".
/// @throws ConfigError naming the text.
SensorFault parseSensorFault(std::string_view text);

/// How a published cloud is changed.
enum class CloudEdit { kNone, kSparse, kHalfAzimuth };

/// One publication of the replay: the ego state and (unless dropped) the cloud of slot `frame`
/// (its recording frame and stamps), `pause_before_s` of extra wall time before it.
struct ReplayStep {
  std::size_t slot = 0;   ///< the period it goes out in (t0 + slot / rate + the stalls so far)
  std::size_t frame = 0;  ///< the slot whose frame and stamp it carries
  bool cloud = true;      ///< false: the ego state only (drop)
  CloudEdit edit = CloudEdit::kNone;
  double pause_before_s = 0.0;  ///< [s] stall before this step
};

/// The publications of `total` slots with these faults, in publication order.
/// @throws ConfigError if a fault's frame is not below total (swap: K + 1 < total) or two faults
///         hit the same frame.
std::vector<ReplayStep> replaySchedule(std::size_t total, const std::vector<SensorFault>& faults);

/// Points a sparse@K cloud keeps (below VisibilityOptions::degenerate_min_points).
inline constexpr std::size_t kSparseCloudPoints = 10;

/// The first n points of the cloud (intensities kept when present).
srq::PointCloud sparseCloud(const srq::PointCloud& cloud, std::size_t n = kSparseCloudPoints);

/// The cloud without the points whose azimuth about sensor_origin (atan2(y - oy, x - ox), in the
/// cloud's frame) is in [0, pi): the right half (y < oy) stays.
srq::PointCloud halfAzimuthCloud(const srq::PointCloud& cloud,
                                 const Eigen::Vector3d& sensor_origin);

}  // namespace srq::dds
