#pragma once
// sensor_msgs/PointCloud2 <-> srq::PointCloud. Fields are found by name and read at their
// declared offset with their declared datatype and the message's byte order, row by row with
// row_step (organised clouds, padding at the end of a row), so any producer's layout reads:
// x, y, z as FLOAT32 or FLOAT64; intensity (optional) as any numeric datatype.

#include <cstdint>
#include <string>

#include "srq/base/point_cloud.hpp"
#include "srq/services/bag/ros_messages.hpp"
#include "srq/services/point_field.hpp"

namespace srq::bag {

struct DecodedCloud {
  srq::PointCloud cloud;
  std::size_t dropped_non_finite = 0;  ///< points with a NaN/Inf coordinate (organised padding)
};

/// The points of `m` in its own frame. @throws ValidationError naming `what` and the field when
/// x/y/z are missing or not FLOAT32/FLOAT64, a field does not fit in point_step, row_step <
/// width point_step, or data is shorter than height row_step.
DecodedCloud decodePointCloud(const PointCloud2& m, const std::string& what);

/// A cloud as PointCloud2: one row, little endian FLOAT32 x, y, z (+ intensity when the cloud
/// has it), the layout of the DDS services' rt/points.
PointCloud2 encodePointCloud(const srq::PointCloud& cloud, const RosHeader& header);

}  // namespace srq::bag
