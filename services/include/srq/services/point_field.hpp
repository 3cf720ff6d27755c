#pragma once
// sensor_msgs/PointField datatypes (ROS 2 PointField.msg) and the one layout srq writes a cloud
// in, shared by the DDS conversions (dds/convert.hpp) and the bag writer (bag/pointcloud2.hpp).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "srq/base/point_cloud.hpp"

namespace srq::point_field {

inline constexpr std::uint8_t kInt8 = 1;
inline constexpr std::uint8_t kUint8 = 2;
inline constexpr std::uint8_t kInt16 = 3;
inline constexpr std::uint8_t kUint16 = 4;
inline constexpr std::uint8_t kInt32 = 5;
inline constexpr std::uint8_t kUint32 = 6;
inline constexpr std::uint8_t kFloat32 = 7;
inline constexpr std::uint8_t kFloat64 = 8;

/// Bytes of one element of `datatype`, 0 for an unknown datatype.
constexpr std::size_t sizeOf(std::uint8_t datatype) {
  switch (datatype) {
    case kInt8:
    case kUint8:
      return 1;
    case kInt16:
    case kUint16:
      return 2;
    case kInt32:
    case kUint32:
    case kFloat32:
      return 4;
    case kFloat64:
      return 8;
    default:
      return 0;
  }
}

/// Writes `cloud` into a PointCloud2-shaped message `m` (fields, height, width, point_step,
/// row_step, is_bigendian, is_dense, data; the header is the caller's): one row, host byte order,
/// FLOAT32 x, y, z at 0, 4, 8 and intensity at 12 when the cloud has it. is_dense is false when a
/// point is not finite.
template <typename PointCloud2Like>
void encodeXyzi(const PointCloud& cloud, PointCloud2Like& m) {
  const bool with_i = cloud.hasIntensity();
  m.fields = {{"x", 0, kFloat32, 1}, {"y", 4, kFloat32, 1}, {"z", 8, kFloat32, 1}};
  if (with_i) {
    m.fields.push_back({"intensity", 12, kFloat32, 1});
  }
  m.point_step = with_i ? 16 : 12;
  m.height = 1;
  m.width = static_cast<std::uint32_t>(cloud.size());
  m.row_step = m.point_step * m.width;
  m.is_bigendian = std::endian::native == std::endian::big;
  m.is_dense = true;
  m.data.resize(static_cast<std::size_t>(m.row_step));
  std::uint8_t* out = m.data.data();
  for (std::size_t i = 0; i < cloud.size(); ++i, out += m.point_step) {
    std::memcpy(out, cloud.xyz[i].data(), 12);
    if (with_i) {
      std::memcpy(out + 12, &cloud.intensity[i], 4);
    }
    if (!cloud.xyz[i].allFinite()) {
      m.is_dense = false;
    }
  }
}

/// A new message of `cloud` (encodeXyzi()) stamped with `header`: the one encoder of the bag's
/// PointCloud2 and the DDS service's.
template <typename PointCloud2Like, typename Header>
PointCloud2Like xyziMessage(const PointCloud& cloud, const Header& header) {
  PointCloud2Like m;
  m.header = header;
  encodeXyzi(cloud, m);
  return m;
}

}  // namespace srq::point_field
