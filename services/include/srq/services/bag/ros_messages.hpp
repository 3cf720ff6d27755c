#pragma once
// The ROS 2 messages srq reads from and writes to bags, as plain C++ values, with their CDR
// encoding (cdr.hpp) written out field by field in .msg order: std_msgs/Header,
// sensor_msgs/PointCloud2 (+ PointField), nav_msgs/Odometry, tf2_msgs/TFMessage
// (geometry_msgs/TransformStamped). decode*() throw ParseError naming `what` and the byte offset
// on a truncated or malformed message.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace srq::bag {

class CdrReader;
class CdrWriter;

/// builtin_interfaces/Time + frame_id.
struct RosHeader {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;

  std::int64_t stampNs() const { return static_cast<std::int64_t>(sec) * 1000000000LL + nanosec; }
  /// [s] since the epoch.
  double stampSeconds() const { return static_cast<double>(stampNs()) * 1e-9; }
  /// The header of stamp `stamp_ns` [ns] (>= 0). @throws InvalidArgument if negative or beyond
  /// int32 seconds.
  static RosHeader fromNs(std::int64_t stamp_ns, std::string frame_id);
};

/// sensor_msgs/PointField.
struct PointField {
  std::string name;
  std::uint32_t offset = 0;   ///< [bytes] from the start of the point
  std::uint8_t datatype = 0;  ///< 1 INT8 .. 8 FLOAT64 (pointcloud2.hpp)
  std::uint32_t count = 1;
};

/// sensor_msgs/PointCloud2 with its data bytes as stored.
struct PointCloud2 {
  RosHeader header;
  std::uint32_t height = 1;
  std::uint32_t width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;  ///< [bytes]
  std::uint32_t row_step = 0;    ///< [bytes]
  std::vector<std::uint8_t> data;
  bool is_dense = true;
};

/// nav_msgs/Odometry: pose of child_frame_id in header.frame_id, twist in child_frame_id.
struct Odometry {
  RosHeader header;
  std::string child_frame_id;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::array<double, 36> pose_covariance{};
  Eigen::Vector3d linear_mps = Eigen::Vector3d::Zero();     ///< [m/s]
  Eigen::Vector3d angular_radps = Eigen::Vector3d::Zero();  ///< [rad/s]
  std::array<double, 36> twist_covariance{};
};

/// geometry_msgs/TransformStamped: T_parent_child (header.frame_id = parent).
struct TransformStamped {
  RosHeader header;
  std::string child_frame_id;
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
};

RosHeader readHeader(CdrReader& r);
void writeHeader(CdrWriter& w, const RosHeader& h);
/// geometry_msgs/Pose (Point + Quaternion); a zero quaternion fails, others are normalised.
Eigen::Isometry3d readPose(CdrReader& r);
void writePose(CdrWriter& w, const Eigen::Isometry3d& pose);

PointCloud2 decodePointCloud2Message(std::span<const std::uint8_t> cdr, const std::string& what);
std::vector<std::uint8_t> encode(const PointCloud2& m);
Odometry decodeOdometry(std::span<const std::uint8_t> cdr, const std::string& what);
std::vector<std::uint8_t> encode(const Odometry& m);
/// tf2_msgs/TFMessage: its transforms.
std::vector<TransformStamped> decodeTfMessage(std::span<const std::uint8_t> cdr,
                                              const std::string& what);
std::vector<std::uint8_t> encodeTfMessage(const std::vector<TransformStamped>& transforms);

}  // namespace srq::bag
