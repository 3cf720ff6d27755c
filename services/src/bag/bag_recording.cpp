#include "srq/services/bag/bag_recording.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "srq/risk/errors.hpp"
#include "srq/services/bag/bag.hpp"
#include "srq/services/bag/cdr.hpp"
#include "srq/services/bag/message_definitions.hpp"
#include "srq/services/bag/pointcloud2.hpp"
#include "srq/services/bag/ros_messages.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::bag {
namespace fs = std::filesystem;
using services::Recording;
using services::RecordingFrame;
using services::StampedPose;

namespace {

constexpr const char* kPointCloud2 = "sensor_msgs/msg/PointCloud2";
constexpr const char* kOdometry = "nav_msgs/msg/Odometry";
constexpr const char* kTfMessage = "tf2_msgs/msg/TFMessage";

/// The one topic of `type`, or "" if none. @throws InputError if several.
std::string topicOfType(const BagInfo& info, const std::string& type, const char* option) {
  std::string found;
  for (const TopicInfo& t : info.topics) {
    if (t.type != type) {
      continue;
    }
    if (!found.empty()) {
      throw InputError(info.path + ": topics " + found + " and " + t.name + " both have type " +
                       type + "; name one with " + option);
    }
    found = t.name;
  }
  return found;
}

struct CloudMessage {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  std::shared_ptr<const std::vector<std::uint8_t>> data;
  std::string what;
};

double yawOf(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d fwd = pose.linear() * Eigen::Vector3d::UnitX();
  return std::atan2(fwd.y(), fwd.x());
}

/// Linear interpolation of the poses' speeds at t, clamped at the ends.
double speedAt(const std::vector<StampedPose>& p, double t) {
  if (p.size() == 1 || t <= p.front().stamp_s) {
    return p.front().speed_mps.value_or(0.0);
  }
  if (t >= p.back().stamp_s) {
    return p.back().speed_mps.value_or(0.0);
  }
  const auto it = std::upper_bound(p.begin(), p.end(), t,
                                   [](double x, const StampedPose& s) { return x < s.stamp_s; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double u = (t - a.stamp_s) / (b.stamp_s - a.stamp_s);
  return (1 - u) * a.speed_mps.value_or(0.0) + u * b.speed_mps.value_or(0.0);
}

/// Planar speed of the pose segment containing t (as folder recordings derive it).
double segmentSpeed(const std::vector<StampedPose>& p, double t) {
  if (p.size() < 2) {
    return 0.0;
  }
  auto it = std::upper_bound(p.begin(), p.end(), t,
                             [](double x, const StampedPose& s) { return x < s.stamp_s; });
  std::size_t hi = static_cast<std::size_t>(it - p.begin());
  const std::size_t i = hi == 0 ? 0 : std::min(hi - 1, p.size() - 2);
  const Eigen::Vector3d d = p[i + 1].pose.translation() - p[i].pose.translation();
  return d.head<2>().norm() / (p[i + 1].stamp_s - p[i].stamp_s);
}

std::string laneMapFormatFor(const std::string& file) {
  const std::string ext = fs::path(file).extension().string();
  if (ext == ".json") {
    return "av2";
  }
  if (ext == ".osm") {
    return "lanelet2";
  }
  return "yaml";
}

}  // namespace

Recording loadBagRecording(const BagInputOptions& o) {
  BagReader reader(o.bag);
  const BagInfo& info = reader.info();
  Recording rec;
  const fs::path bag_path(o.bag);
  const fs::path bag_dir = fs::is_directory(bag_path) ? bag_path : bag_path.parent_path();
  rec.manifest_file = o.bag;
  rec.name = fs::path(o.bag).lexically_normal().filename().string();

  // Manifest (optional).
  std::string manifest = o.manifest;
  if (manifest.empty() && fs::is_regular_file(bag_dir / "srq_bag.yaml")) {
    manifest = (bag_dir / "srq_bag.yaml").string();
  }
  std::string cloud_topic = o.cloud_topic;
  std::string pose_topic = o.pose_topic;
  std::string clouds_frame = o.clouds_frame;
  std::string ego_frame = "base_link";
  std::string map_frame = "map";
  double tolerance_s = 0.01;
  bool have_lane_map = false;
  // A flag + value, not std::optional: GCC 12 warns maybe-uninitialized on optional<Isometry3d>.
  bool have_sensor = o.sensor_pose_ego.has_value();
  Eigen::Isometry3d sensor = have_sensor ? *o.sensor_pose_ego : Eigen::Isometry3d::Identity();
  if (!manifest.empty()) {
    config::Section root = config::Section::fromFile(manifest);
    const std::string base = fs::path(manifest).parent_path().string();
    root.get("name", rec.name);
    std::string s;
    root.get("cloud_topic", s);
    cloud_topic = cloud_topic.empty() ? s : cloud_topic;
    s.clear();
    root.get("pose_topic", s);
    pose_topic = pose_topic.empty() ? s : pose_topic;
    s.clear();
    root.get("clouds_frame", s);
    clouds_frame = clouds_frame.empty() ? s : clouds_frame;
    root.get("ego_frame", ego_frame);
    root.get("map_frame", map_frame);
    root.get("tolerance_s", tolerance_s);
    if (root.has("lane_map") && o.lane_map_file.empty()) {
      config::Section lm = root.child("lane_map");
      rec.lane_map = services::readLaneMapSection(lm, base);
      have_lane_map = true;
    }
    if (root.has("route")) {
      services::readRouteKey(root, rec);
    }
    if (root.has("sensor") && !have_sensor) {
      config::Section sec = root.child("sensor");
      sensor = services::readSensorSection(sec, base);
      have_sensor = true;
    }
    if (root.has("ego")) {
      config::Section ego = root.child("ego");
      services::readEgoFootprint(ego, rec);
    }
    root.finish();
    rec.manifest_file = manifest;
  }
  if (!o.lane_map_file.empty()) {
    if (!fs::is_regular_file(o.lane_map_file)) {
      throw IoError(o.lane_map_file + ": --lane-map: no such file");
    }
    rec.lane_map.file = o.lane_map_file;
    rec.lane_map.format =
        o.lane_map_format.empty() ? laneMapFormatFor(o.lane_map_file) : o.lane_map_format;
    rec.lane_map.origin_lat_deg = o.origin_lat_deg;
    rec.lane_map.origin_lon_deg = o.origin_lon_deg;
    have_lane_map = true;
  }
  if (!have_lane_map) {
    throw ConfigError(o.bag +
                      ": no lane map (give --lane-map FILE or lane_map: in the bag manifest)");
  }
  if (!o.route.empty()) {
    rec.route = o.route;
    rec.route_auto = false;
  } else if (o.route_auto) {
    rec.route.clear();
    rec.route_auto = true;
  }
  if (rec.route.empty() && !rec.route_auto) {
    throw ConfigError(o.bag +
                      ": no route (give --route ID,ID,... or --route auto, or route: in the bag "
                      "manifest)");
  }
  if (!(tolerance_s >= 0.0)) {
    throw ConfigError(manifest + ": tolerance_s: must be >= 0");
  }

  // Topics.
  if (cloud_topic.empty()) {
    cloud_topic = topicOfType(info, kPointCloud2, "--cloud-topic");
    if (cloud_topic.empty()) {
      throw InputError(o.bag + ": no sensor_msgs/msg/PointCloud2 topic");
    }
  }
  const TopicInfo* ct = info.topic(cloud_topic);
  if (ct == nullptr || ct->type != kPointCloud2) {
    throw InputError(
        o.bag + ": cloud topic " + cloud_topic +
        (ct == nullptr ? " is not in the bag" : " has type " + ct->type + ", not " + kPointCloud2));
  }
  if (pose_topic.empty()) {
    pose_topic = topicOfType(info, kOdometry, "--pose-topic");
    if (pose_topic.empty() && info.topic("/tf") != nullptr) {
      pose_topic = "/tf";
    }
    if (pose_topic.empty()) {
      throw InputError(o.bag + ": no ego pose topic (nav_msgs/msg/Odometry or /tf)");
    }
  }
  const TopicInfo* pt = info.topic(pose_topic);
  if (pt == nullptr || (pt->type != kOdometry && pt->type != kTfMessage)) {
    throw InputError(o.bag + ": pose topic " + pose_topic +
                     (pt == nullptr
                          ? " is not in the bag"
                          : " has type " + pt->type + ", not " + kOdometry + " or " + kTfMessage));
  }
  const bool odometry = pt->type == kOdometry;

  // Messages.
  std::vector<CloudMessage> clouds;
  std::vector<StampedPose> poses;
  std::vector<TransformStamped> statics;
  bool any_twist = false;
  std::vector<std::string> wanted = {cloud_topic, pose_topic};
  if (info.topic("/tf_static") != nullptr) {
    wanted.emplace_back("/tf_static");
  }
  std::map<std::size_t, std::size_t> seen;
  reader.readMessages(wanted, [&](std::size_t k, std::int64_t ns, std::span<const std::uint8_t> d) {
    const TopicInfo& t = info.topics[k];
    const std::string what = o.bag + ": " + t.name + " message " + std::to_string(seen[k]++) +
                             " (bag time " + std::to_string(ns) + " ns)";
    if (t.name == cloud_topic) {
      CdrReader r(d, what);
      const RosHeader h = readHeader(r);
      CloudMessage c;
      c.stamp_ns = h.stampNs() > 0 ? h.stampNs() : ns;
      c.frame_id = h.frame_id;
      c.data = std::make_shared<const std::vector<std::uint8_t>>(d.begin(), d.end());
      c.what = what;
      clouds.push_back(std::move(c));
    } else if (t.name == pose_topic && odometry) {
      const Odometry m = decodeOdometry(d, what);
      StampedPose p;
      p.stamp_s = m.header.stampSeconds();
      p.pose = m.pose;
      p.speed_mps = m.linear_mps.head<2>().norm();
      any_twist = any_twist || m.linear_mps.head<2>().norm() > 0.0;
      if (!m.child_frame_id.empty()) {
        ego_frame = m.child_frame_id;
      }
      poses.push_back(p);
    } else if (t.name == pose_topic) {
      for (const TransformStamped& tf : decodeTfMessage(d, what)) {
        if (tf.header.frame_id == map_frame && tf.child_frame_id == ego_frame) {
          poses.push_back({tf.header.stampSeconds(), tf.transform, std::nullopt, std::nullopt});
        }
      }
    } else {
      for (const TransformStamped& tf : decodeTfMessage(d, what)) {
        statics.push_back(tf);
      }
    }
  });
  if (clouds.empty()) {
    throw InputError(o.bag + ": cloud topic " + cloud_topic + " has no messages");
  }
  if (poses.empty()) {
    throw InputError(
        o.bag + ": pose topic " + pose_topic + " has no " +
        (odometry ? std::string("messages") : map_frame + " -> " + ego_frame + " transforms"));
  }
  std::stable_sort(clouds.begin(), clouds.end(),
                   [](const auto& a, const auto& b) { return a.stamp_ns < b.stamp_ns; });
  std::stable_sort(poses.begin(), poses.end(),
                   [](const auto& a, const auto& b) { return a.stamp_s < b.stamp_s; });
  // Equal pose stamps: keep the last (a re-published pose), so the interpolation is defined.
  std::vector<StampedPose> unique;
  for (const auto& p : poses) {
    if (!unique.empty() && p.stamp_s <= unique.back().stamp_s) {
      unique.back() = p;
    } else {
      unique.push_back(p);
    }
  }
  poses = std::move(unique);

  // Cloud frame and sensor mounting.
  const std::string cloud_frame_id = clouds.front().frame_id;
  if (clouds_frame.empty()) {
    clouds_frame = cloud_frame_id == ego_frame ? "ego" : "sensor";
  }
  if (clouds_frame != "ego" && clouds_frame != "sensor") {
    throw ConfigError(o.bag + ": clouds frame must be ego or sensor, not '" + clouds_frame + "'");
  }
  rec.clouds_in_ego_frame = clouds_frame == "ego";
  if (!have_sensor) {
    for (const auto& tf : statics) {
      if (tf.header.frame_id == ego_frame &&
          (tf.child_frame_id == cloud_frame_id || rec.clouds_in_ego_frame)) {
        sensor = tf.transform;
        have_sensor = true;
        break;
      }
    }
  }
  if (!have_sensor) {
    throw ConfigError(o.bag + ": sensor mounting unknown (no /tf_static " + ego_frame + " -> " +
                      cloud_frame_id + "; give --sensor-pose or sensor: in the bag manifest)");
  }
  rec.sensor_pose_ego = sensor;

  // Frames.
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    const CloudMessage& c = clouds[i];
    RecordingFrame f;
    f.index = i;
    f.cloud_file = c.what;
    f.format = "bag";
    f.stamp_s = static_cast<double>(c.stamp_ns) * 1e-9;
    if (!rec.frames.empty() && f.stamp_s <= rec.frames.back().stamp_s) {
      throw InputError(c.what + ": cloud stamp repeats the previous cloud's");
    }
    f.ego_pose_map = services::interpolatePose(poses, f.stamp_s, tolerance_s,
                                               c.what + " (poses " + pose_topic + ")");
    f.yaw_rad = yawOf(f.ego_pose_map);
    f.speed_mps = any_twist ? speedAt(poses, f.stamp_s) : segmentSpeed(poses, f.stamp_s);
    f.load_cloud = [data = c.data, what = c.what] {
      return decodePointCloud(decodePointCloud2Message(*data, what), what).cloud;
    };
    rec.frames.push_back(std::move(f));
  }
  auto& fr = rec.frames;
  if (fr.size() >= 2) {
    for (std::size_t k = 0; k < fr.size(); ++k) {
      const std::size_t a = k == 0 ? 0 : k - 1;
      const std::size_t b = k + 1 < fr.size() ? k + 1 : k;
      fr[k].accel_mps2 = (fr[b].speed_mps - fr[a].speed_mps) / (fr[b].stamp_s - fr[a].stamp_s);
    }
  }
  return rec;
}

namespace {
std::int64_t toNs(double s) { return std::llround(s * 1e9); }
}  // namespace

std::size_t writeRecordingBag(const Recording& rec, const std::string& folder,
                              const std::string& storage, const std::string& compression) {
  McapCompression comp = McapCompression::kNone;
  if (compression == "zstd") {
    comp = McapCompression::kZstd;
  } else if (compression == "lz4") {
    comp = McapCompression::kLz4;
  } else if (!compression.empty() && compression != "none") {
    throw InvalidArgument("--compression: '" + compression + "' is not none, zstd or lz4");
  }
  const std::string cloud_frame = rec.clouds_in_ego_frame ? "base_link" : "lidar";
  {
    BagWriter w(folder, storage, comp);
    const std::size_t t_static =
        w.addTopic("/tf_static", kTfMessage, true, messageDefinition(kTfMessage));
    const std::size_t t_points =
        w.addTopic("/points", kPointCloud2, false, messageDefinition(kPointCloud2));
    const std::size_t t_odom = w.addTopic("/odom", kOdometry, false, messageDefinition(kOdometry));
    const std::int64_t t0 = toNs(rec.frames.empty() ? 0.0 : rec.frames.front().stamp_s);
    TransformStamped mount;
    mount.header = RosHeader::fromNs(t0, "base_link");
    mount.child_frame_id = "lidar";
    mount.transform = rec.sensor_pose_ego;
    w.write(t_static, t0, encodeTfMessage({mount}));
    for (const RecordingFrame& f : rec.frames) {
      const std::int64_t ns = toNs(f.stamp_s);
      Odometry odom;
      odom.header = RosHeader::fromNs(ns, "map");
      odom.child_frame_id = "base_link";
      odom.pose = f.ego_pose_map;
      odom.linear_mps = Eigen::Vector3d(f.speed_mps, 0.0, 0.0);
      w.write(t_odom, ns, encode(odom));
      const PointCloud2 cloud = encodePointCloud(f.loadCloud(), RosHeader::fromNs(ns, cloud_frame));
      w.write(t_points, ns, encode(cloud));
    }
    w.close();
  }
  // The bag manifest: what a bag does not carry.
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap;
  y << YAML::Key << "name" << YAML::Value << rec.name;
  y << YAML::Key << "cloud_topic" << YAML::Value << "/points";
  y << YAML::Key << "pose_topic" << YAML::Value << "/odom";
  y << YAML::Key << "clouds_frame" << YAML::Value << (rec.clouds_in_ego_frame ? "ego" : "sensor");
  y << YAML::Key << "lane_map" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "file" << YAML::Value
    << fs::absolute(rec.lane_map.file).lexically_normal().string();
  y << YAML::Key << "format" << YAML::Value << rec.lane_map.format;
  if (rec.lane_map.origin_lat_deg) {
    y << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "lat"
      << YAML::Value << *rec.lane_map.origin_lat_deg << YAML::Key << "lon" << YAML::Value
      << *rec.lane_map.origin_lon_deg << YAML::EndMap;
  }
  y << YAML::EndMap;
  if (rec.route_auto && rec.route.empty()) {
    y << YAML::Key << "route" << YAML::Value << "auto";
  } else {
    y << YAML::Key << "route" << YAML::Value << YAML::Flow << rec.route;
  }
  const Eigen::Vector3d t = rec.sensor_pose_ego.translation();
  const Eigen::Quaterniond q(rec.sensor_pose_ego.linear());
  y << YAML::Key << "sensor" << YAML::Value << YAML::Flow << YAML::BeginMap;
  y << YAML::Key << "x" << YAML::Value << t.x() << YAML::Key << "y" << YAML::Value << t.y()
    << YAML::Key << "z" << YAML::Value << t.z() << YAML::Key << "qw" << YAML::Value << q.w()
    << YAML::Key << "qx" << YAML::Value << q.x() << YAML::Key << "qy" << YAML::Value << q.y()
    << YAML::Key << "qz" << YAML::Value << q.z() << YAML::EndMap;
  y << YAML::Key << "ego" << YAML::Value << YAML::Flow << YAML::BeginMap;
  y << YAML::Key << "length_m" << YAML::Value << rec.ego_length_m << YAML::Key << "width_m"
    << YAML::Value << rec.ego_width_m << YAML::Key << "center_x_m" << YAML::Value
    << rec.ego_center_x_m << YAML::EndMap;
  y << YAML::EndMap;
  const fs::path mf = fs::path(folder) / "srq_bag.yaml";
  std::ofstream out(mf, std::ios::binary | std::ios::trunc);
  out << "# srq bag manifest (README.md, \"ROS 2 bags\"): what the bag does not carry.\n"
      << y.c_str() << "\n";
  if (!out) {
    throw IoError(mf.string() + ": cannot write");
  }
  return rec.frames.size();
}

}  // namespace srq::bag
