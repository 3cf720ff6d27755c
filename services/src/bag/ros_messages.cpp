#include "srq/services/bag/ros_messages.hpp"

#include <cmath>
#include <limits>

#include "srq/base/errors.hpp"
#include "srq/services/bag/cdr.hpp"

namespace srq::bag {

RosHeader RosHeader::fromNs(std::int64_t stamp_ns, std::string frame_id) {
  if (stamp_ns < 0 || stamp_ns / 1000000000LL >
                          static_cast<std::int64_t>(std::numeric_limits<std::int32_t>::max())) {
    throw InvalidArgument("stamp " + std::to_string(stamp_ns) +
                          " ns does not fit builtin_interfaces/Time (0 .. 2^31 - 1 s)");
  }
  RosHeader h;
  h.sec = static_cast<std::int32_t>(stamp_ns / 1000000000LL);
  h.nanosec = static_cast<std::uint32_t>(stamp_ns % 1000000000LL);
  h.frame_id = std::move(frame_id);
  return h;
}

RosHeader readHeader(CdrReader& r) {
  RosHeader h;
  h.sec = r.i32();
  h.nanosec = r.u32();
  if (h.nanosec >= 1000000000U) {
    r.fail("header.stamp.nanosec " + std::to_string(h.nanosec) + " is not < 1e9");
  }
  h.frame_id = r.string();
  return h;
}

void writeHeader(CdrWriter& w, const RosHeader& h) {
  w.i32(h.sec);
  w.u32(h.nanosec);
  w.string(h.frame_id);
}

Eigen::Isometry3d readPose(CdrReader& r) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const double x = r.f64();
  const double y = r.f64();
  const double z = r.f64();
  const double qx = r.f64();
  const double qy = r.f64();
  const double qz = r.f64();
  const double qw = r.f64();
  const Eigen::Quaterniond q(qw, qx, qy, qz);
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !q.coeffs().allFinite()) {
    r.fail("pose is not finite");
  }
  if (q.norm() < 1e-6) {
    r.fail("pose orientation is a zero quaternion");
  }
  pose.translation() = Eigen::Vector3d(x, y, z);
  pose.linear() = q.normalized().toRotationMatrix();
  return pose;
}

void writePose(CdrWriter& w, const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d t = pose.translation();
  const Eigen::Quaterniond q(pose.linear());
  w.f64(t.x());
  w.f64(t.y());
  w.f64(t.z());
  w.f64(q.x());
  w.f64(q.y());
  w.f64(q.z());
  w.f64(q.w());
}

PointCloud2 decodePointCloud2Message(std::span<const std::uint8_t> cdr, const std::string& what) {
  CdrReader r(cdr, what + " (sensor_msgs/msg/PointCloud2)");
  PointCloud2 m;
  m.header = readHeader(r);
  m.height = r.u32();
  m.width = r.u32();
  // A PointField takes at least 4 (name length) + 4 + 1 + 4 bytes.
  const std::uint32_t nf = r.sequenceLength(13);
  m.fields.resize(nf);
  for (PointField& f : m.fields) {
    f.name = r.string();
    f.offset = r.u32();
    f.datatype = r.u8();
    f.count = r.u32();
  }
  m.is_bigendian = r.boolean();
  m.point_step = r.u32();
  m.row_step = r.u32();
  m.data = r.byteSequence();
  m.is_dense = r.boolean();
  return m;
}

std::vector<std::uint8_t> encode(const PointCloud2& m) {
  CdrWriter w;
  writeHeader(w, m.header);
  w.u32(m.height);
  w.u32(m.width);
  w.sequence(m.fields, [&w](const PointField& f) {
    w.string(f.name);
    w.u32(f.offset);
    w.u8(f.datatype);
    w.u32(f.count);
  });
  w.boolean(m.is_bigendian);
  w.u32(m.point_step);
  w.u32(m.row_step);
  w.byteSequence(m.data);
  w.boolean(m.is_dense);
  return w.take();
}

Odometry decodeOdometry(std::span<const std::uint8_t> cdr, const std::string& what) {
  CdrReader r(cdr, what + " (nav_msgs/msg/Odometry)");
  Odometry m;
  m.header = readHeader(r);
  m.child_frame_id = r.string();
  m.pose = readPose(r);
  r.f64Array(m.pose_covariance);
  r.f64Array({m.linear_mps.data(), 3});
  r.f64Array({m.angular_radps.data(), 3});
  r.f64Array(m.twist_covariance);
  return m;
}

std::vector<std::uint8_t> encode(const Odometry& m) {
  CdrWriter w;
  writeHeader(w, m.header);
  w.string(m.child_frame_id);
  writePose(w, m.pose);
  w.f64Array(m.pose_covariance);
  w.f64Array({m.linear_mps.data(), 3});
  w.f64Array({m.angular_radps.data(), 3});
  w.f64Array(m.twist_covariance);
  return w.take();
}

std::vector<TransformStamped> decodeTfMessage(std::span<const std::uint8_t> cdr,
                                              const std::string& what) {
  CdrReader r(cdr, what + " (tf2_msgs/msg/TFMessage)");
  // A TransformStamped takes at least 8 (stamp) + 4 + 4 (two strings) + 56 (transform) bytes.
  const std::uint32_t n = r.sequenceLength(72);
  std::vector<TransformStamped> out(n);
  for (TransformStamped& t : out) {
    t.header = readHeader(r);
    t.child_frame_id = r.string();
    t.transform = readPose(r);  // Vector3 + Quaternion: the same layout as Pose
  }
  return out;
}

std::vector<std::uint8_t> encodeTfMessage(const std::vector<TransformStamped>& transforms) {
  CdrWriter w;
  w.sequence(transforms, [&w](const TransformStamped& t) {
    writeHeader(w, t.header);
    w.string(t.child_frame_id);
    writePose(w, t.transform);
  });
  return w.take();
}

}  // namespace srq::bag
