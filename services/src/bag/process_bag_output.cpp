#include "srq/services/bag/process_bag_output.hpp"

#include <cmath>

#include "srq/services/bag/bag.hpp"
#include "srq/services/bag/cdr.hpp"
#include "srq/services/bag/message_definitions.hpp"
#include "srq/services/bag/pointcloud2.hpp"
#include "srq/services/bag/ros_messages.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/dds/convert_planning.hpp"

namespace srq::bag {
namespace {

RosHeader header(const dds::HeaderValue& h) {
  return RosHeader::fromNs(std::llround(h.stamp_s * 1e9), h.frame_id);
}

std::vector<std::uint8_t> encode(const dds::ImageMessage& m) {
  CdrWriter w;
  writeHeader(w, header(m.header));
  w.u32(m.height);
  w.u32(m.width);
  w.string(m.encoding);
  w.u8(m.is_bigendian ? 1 : 0);
  w.u32(m.step);
  w.byteSequence(m.data);
  return w.take();
}

std::vector<std::uint8_t> encode(const dds::OccupancyGridMessage& m) {
  CdrWriter w;
  const RosHeader h = header(m.header);
  writeHeader(w, h);
  w.i32(h.sec);  // map_load_time
  w.u32(h.nanosec);
  w.f32(m.resolution_m);
  w.u32(m.width);
  w.u32(m.height);
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  origin.translation() = Eigen::Vector3d(m.origin_x_m, m.origin_y_m, 0.0);
  writePose(w, origin);
  w.sequence(m.data, [&w](std::int8_t v) { w.i8(v); });
  return w.take();
}

std::vector<std::uint8_t> encode(const dds::SpeedLimitsMessage& m) {
  CdrWriter w;
  writeHeader(w, header(m.header));
  w.f64(m.ego_s_m);
  w.f64(m.stop_decel_mps2);
  w.f64(m.stop_margin_m);
  w.sequence(m.limits, [&w](const dds::SpeedLimitValue& l) {
    w.f64(l.s_start_m);
    w.f64(l.s_end_m);
    w.f64(l.v_max_mps);
    w.string(l.reason);
    w.f64(l.risk);
  });
  return w.take();
}

std::vector<std::uint8_t> encode(const dds::SpeedProfileMessage& m) {
  CdrWriter w;
  writeHeader(w, header(m.header));
  w.f64Sequence(m.t_s);
  w.f64Sequence(m.s_m);
  w.f64Sequence(m.v_mps);
  w.f64Sequence(m.a_mps2);
  w.f64Sequence(m.j_mps3);
  w.string(m.termination);
  w.i32(m.iterations);
  w.f64(m.final_cost);
  w.f64(m.max_violation_mps);
  w.boolean(m.usable);
  w.string(m.status);
  return w.take();
}

}  // namespace

ProcessBagOutput::ProcessBagOutput(const std::string& folder, const std::string& storage,
                                   const services::Recording& /*rec*/)
    : writer_(std::make_unique<BagWriter>(folder, storage)) {
  auto add = [&](const char* name, const char* type, bool latched) {
    return writer_->addTopic(name, type, latched, messageDefinition(type));
  };
  // Latched as the DDS services' topics are (topics.cpp): limits, profile, visibility.
  tf_static_ = add("/tf_static", "tf2_msgs/msg/TFMessage", true);
  points_ = add("/points", "sensor_msgs/msg/PointCloud2", false);
  odom_ = add("/odom", "nav_msgs/msg/Odometry", false);
  limits_ = add("/speed_limits", "srq_msgs/msg/SpeedLimits", true);
  profile_ = add("/speed_profile", "srq_msgs/msg/SpeedProfile", true);
  risk_ = add("/occlusion_risk", "sensor_msgs/msg/Image", false);
  heatmap_ = add("/occlusion_risk/heatmap", "sensor_msgs/msg/Image", false);
  visibility_ = add("/visibility", "nav_msgs/msg/OccupancyGrid", true);
}

ProcessBagOutput::~ProcessBagOutput() = default;

void ProcessBagOutput::writeFrame(const services::Recording& rec, const services::RecordingFrame& f,
                                  const services::FrameOutput& out,
                                  const services::RgbImage& heatmap) {
  const std::int64_t ns = std::llround(f.stamp_s * 1e9);
  const dds::HeaderValue map_header{f.stamp_s, "map"};
  const std::string cloud_frame = rec.clouds_in_ego_frame ? "base_link" : "lidar";
  if (!wrote_static_) {
    TransformStamped mount;
    mount.header = RosHeader::fromNs(ns, "base_link");
    mount.child_frame_id = "lidar";
    mount.transform = rec.sensor_pose_ego;
    writer_->write(tf_static_, ns, encodeTfMessage({mount}));
    wrote_static_ = true;
  }
  writer_->write(points_, ns,
                 bag::encode(encodePointCloud(f.loadCloud(), RosHeader::fromNs(ns, cloud_frame))));
  Odometry odom;
  odom.header = RosHeader::fromNs(ns, "map");
  odom.child_frame_id = "base_link";
  odom.pose = f.ego_pose_map;
  odom.linear_mps = Eigen::Vector3d(f.speed_mps, 0.0, 0.0);
  writer_->write(odom_, ns, bag::encode(odom));
  writer_->write(limits_, ns,
                 encode(dds::toSpeedLimits(out.limits, out.ego_route_s_m, map_header)));
  if (out.planned) {
    writer_->write(profile_, ns, encode(dds::toSpeedProfile(out.profile, map_header)));
  }
  if (out.painted) {
    writer_->write(risk_, ns, encode(dds::toRiskImage(out.risk_map, map_header)));
  }
  writer_->write(
      heatmap_, ns,
      encode(dds::toRgbImage(static_cast<std::uint32_t>(heatmap.width),
                             static_cast<std::uint32_t>(heatmap.height), heatmap.rgb, map_header)));
  writer_->write(visibility_, ns, encode(dds::toOccupancyGrid(out.visibility, map_header)));
}

void ProcessBagOutput::close() { writer_->close(); }

}  // namespace srq::bag
