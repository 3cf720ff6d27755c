#include "srq/services/bag/bag_recording.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "srq/base/errors.hpp"
#include "srq/base/point_cloud.hpp"
#include "srq/services/bag/bag.hpp"
#include "srq/services/bag/cdr.hpp"
#include "srq/services/bag/message_definitions.hpp"
#include "srq/services/bag/pointcloud2.hpp"
#include "srq/services/bag/ros_messages.hpp"
#include "srq/services/files.hpp"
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

/// --lane-map-format, or the format of the file's extension (yaml for anything unknown).
LaneMapFormat laneMapFormatFor(const std::string& file, const std::string& option) {
  if (option.empty()) {
    return guessLaneMapFormat(file).value_or(LaneMapFormat::kYaml);
  }
  const auto format = parseLaneMapFormat(option);
  if (!format) {
    throw InvalidArgument("--lane-map-format: must be yaml, lanelet2 or av2, not '" + option + "'");
  }
  return *format;
}

}  // namespace

namespace {

/// loadBagRecording's steps on the state they share: the options, the open bag, the recording
/// being filled, what the manifest and the options say about topics and frames, and the
/// messages read.
class BagLoader {
 public:
  explicit BagLoader(const BagInputOptions& o)
      : o_(o),
        reader_(o.bag),
        info_(reader_.info()),
        have_sensor_(o.sensor_pose_ego.has_value()),
        sensor_(have_sensor_ ? *o.sensor_pose_ego : Eigen::Isometry3d::Identity()) {
    rec_.manifest_file = o.bag;
    rec_.name = fs::path(o.bag).lexically_normal().filename().string();
  }

  Recording load() {
    readManifest();
    applyOptions();
    chooseCloudTopic();
    choosePoseTopic();
    readMessages();
    orderMessages();
    mountSensor();
    addFrames();
    return std::move(rec_);
  }

 private:
  /// The bag manifest (optional: given, or srq_bag.yaml beside the bag). Topics and the cloud
  /// frame given as options win over the manifest's, and so do a lane map and a sensor mounting.
  void readManifest() {
    const fs::path bag_path(o_.bag);
    const fs::path bag_dir = services::isDirectory(bag_path) ? bag_path : bag_path.parent_path();
    manifest_ = o_.manifest;
    if (manifest_.empty() && services::isRegularFile(bag_dir / "srq_bag.yaml")) {
      manifest_ = (bag_dir / "srq_bag.yaml").string();
    }
    cloud_topic_ = o_.cloud_topic;
    pose_topic_ = o_.pose_topic;
    clouds_frame_ = o_.clouds_frame;
    if (manifest_.empty()) {
      return;
    }
    config::Section root = config::Section::fromFile(manifest_);
    const std::string base = fs::path(manifest_).parent_path().string();
    root.get("name", rec_.name);
    std::string s;
    root.get("cloud_topic", s);
    cloud_topic_ = cloud_topic_.empty() ? s : cloud_topic_;
    s.clear();
    root.get("pose_topic", s);
    pose_topic_ = pose_topic_.empty() ? s : pose_topic_;
    s.clear();
    root.get("clouds_frame", s);
    clouds_frame_ = clouds_frame_.empty() ? s : clouds_frame_;
    root.get("ego_frame", ego_frame_);
    root.get("map_frame", map_frame_);
    root.get("tolerance_s", tolerance_s_);
    if (root.has("lane_map") && o_.lane_map_file.empty()) {
      config::Section lm = root.child("lane_map");
      rec_.lane_map = services::readLaneMapSection(lm, base);
      have_lane_map_ = true;
    }
    if (root.has("route")) {
      services::readRouteKey(root, rec_);
    }
    if (root.has("sensor") && !have_sensor_) {
      config::Section sec = root.child("sensor");
      sensor_ = services::readSensorSection(sec, base);
      have_sensor_ = true;
    }
    if (root.has("ego")) {
      config::Section ego = root.child("ego");
      services::readEgoFootprint(ego, rec_);
    }
    root.finish();
    rec_.manifest_file = manifest_;
  }

  /// The lane map and route options (over the manifest's); both must be known by now.
  void applyOptions() {
    if (!o_.lane_map_file.empty()) {
      if (!services::isRegularFile(o_.lane_map_file)) {
        throw IoError(o_.lane_map_file + ": --lane-map: no such file");
      }
      rec_.lane_map.file = o_.lane_map_file;
      rec_.lane_map.format = laneMapFormatFor(o_.lane_map_file, o_.lane_map_format);
      rec_.lane_map.origin_lat_deg = o_.origin_lat_deg;
      rec_.lane_map.origin_lon_deg = o_.origin_lon_deg;
      have_lane_map_ = true;
    }
    if (!have_lane_map_) {
      throw ConfigError(o_.bag +
                        ": no lane map (give --lane-map FILE or lane_map: in the bag manifest)");
    }
    if (!o_.route.empty()) {
      rec_.route = o_.route;
      rec_.route_auto = false;
    } else if (o_.route_auto) {
      rec_.route.clear();
      rec_.route_auto = true;
    }
    if (rec_.route.empty() && !rec_.route_auto) {
      throw ConfigError(o_.bag +
                        ": no route (give --route ID,ID,... or --route auto, or route: in the bag "
                        "manifest)");
    }
    if (!(tolerance_s_ >= 0.0)) {
      throw ConfigError(manifest_ + ": tolerance_s: must be >= 0");
    }
  }

  /// The named cloud topic, or the bag's one PointCloud2 topic.
  void chooseCloudTopic() {
    if (cloud_topic_.empty()) {
      cloud_topic_ = topicOfType(info_, kPointCloud2, "--cloud-topic");
      if (cloud_topic_.empty()) {
        throw InputError(o_.bag + ": no sensor_msgs/msg/PointCloud2 topic");
      }
    }
    const TopicInfo* ct = info_.topic(cloud_topic_);
    if (ct == nullptr || ct->type != kPointCloud2) {
      throw InputError(o_.bag + ": cloud topic " + cloud_topic_ +
                       (ct == nullptr ? " is not in the bag"
                                      : " has type " + ct->type + ", not " + kPointCloud2));
    }
  }

  /// The named pose topic, or the bag's one Odometry topic, or /tf.
  void choosePoseTopic() {
    if (pose_topic_.empty()) {
      pose_topic_ = topicOfType(info_, kOdometry, "--pose-topic");
      if (pose_topic_.empty() && info_.topic("/tf") != nullptr) {
        pose_topic_ = "/tf";
      }
      if (pose_topic_.empty()) {
        throw InputError(o_.bag + ": no ego pose topic (nav_msgs/msg/Odometry or /tf)");
      }
    }
    const TopicInfo* pt = info_.topic(pose_topic_);
    if (pt == nullptr || (pt->type != kOdometry && pt->type != kTfMessage)) {
      throw InputError(
          o_.bag + ": pose topic " + pose_topic_ +
          (pt == nullptr ? " is not in the bag"
                         : " has type " + pt->type + ", not " + kOdometry + " or " + kTfMessage));
    }
    odometry_ = pt->type == kOdometry;
  }

  /// Clouds (kept encoded, decoded when a frame is loaded), ego poses and static transforms.
  void readMessages() {
    std::vector<std::string> wanted = {cloud_topic_, pose_topic_};
    if (info_.topic("/tf_static") != nullptr) {
      wanted.emplace_back("/tf_static");
    }
    std::map<std::size_t, std::size_t> seen;
    reader_.readMessages(wanted, [&](std::size_t k, std::int64_t ns,
                                     std::span<const std::uint8_t> d) {
      const TopicInfo& t = info_.topics[k];
      const std::string what = o_.bag + ": " + t.name + " message " + std::to_string(seen[k]++) +
                               " (bag time " + std::to_string(ns) + " ns)";
      if (t.name == cloud_topic_) {
        addCloud(ns, d, what);
      } else if (t.name == pose_topic_) {
        addPoses(d, what);
      } else {
        for (const TransformStamped& tf : decodeTfMessage(d, what)) {
          statics_.push_back(tf);
        }
      }
    });
  }

  void addCloud(std::int64_t ns, std::span<const std::uint8_t> d, const std::string& what) {
    CdrReader r(d, what);
    const RosHeader h = readHeader(r);
    CloudMessage c;
    c.stamp_ns = h.stampNs() > 0 ? h.stampNs() : ns;
    c.frame_id = h.frame_id;
    c.data = std::make_shared<const std::vector<std::uint8_t>>(d.begin(), d.end());
    c.what = what;
    clouds_.push_back(std::move(c));
  }

  /// An Odometry message (which also names the ego frame), or the map -> ego transforms of a
  /// TFMessage.
  void addPoses(std::span<const std::uint8_t> d, const std::string& what) {
    if (odometry_) {
      const Odometry m = decodeOdometry(d, what);
      StampedPose p;
      p.stamp_s = m.header.stampSeconds();
      p.pose = m.pose;
      p.speed_mps = m.linear_mps.head<2>().norm();
      any_twist_ = any_twist_ || m.linear_mps.head<2>().norm() > 0.0;
      if (!m.child_frame_id.empty()) {
        ego_frame_ = m.child_frame_id;
      }
      poses_.push_back(p);
      return;
    }
    for (const TransformStamped& tf : decodeTfMessage(d, what)) {
      if (tf.header.frame_id == map_frame_ && tf.child_frame_id == ego_frame_) {
        poses_.push_back({tf.header.stampSeconds(), tf.transform, std::nullopt, std::nullopt});
      }
    }
  }

  /// Clouds and poses in stamp order. Equal pose stamps: keep the last (a re-published pose),
  /// so the interpolation is defined.
  void orderMessages() {
    if (clouds_.empty()) {
      throw InputError(o_.bag + ": cloud topic " + cloud_topic_ + " has no messages");
    }
    if (poses_.empty()) {
      throw InputError(
          o_.bag + ": pose topic " + pose_topic_ + " has no " +
          (odometry_ ? std::string("messages") : map_frame_ + " -> " + ego_frame_ + " transforms"));
    }
    std::stable_sort(clouds_.begin(), clouds_.end(),
                     [](const auto& a, const auto& b) { return a.stamp_ns < b.stamp_ns; });
    std::stable_sort(poses_.begin(), poses_.end(),
                     [](const auto& a, const auto& b) { return a.stamp_s < b.stamp_s; });
    std::vector<StampedPose> unique;
    for (const auto& p : poses_) {
      if (!unique.empty() && p.stamp_s <= unique.back().stamp_s) {
        unique.back() = p;
      } else {
        unique.push_back(p);
      }
    }
    poses_ = std::move(unique);
  }

  /// The clouds' frame (ego or sensor; by default from the first cloud's frame id) and the
  /// sensor mounting (given, or the /tf_static ego -> sensor transform).
  void mountSensor() {
    const std::string cloud_frame_id = clouds_.front().frame_id;
    if (clouds_frame_.empty()) {
      clouds_frame_ = cloud_frame_id == ego_frame_ ? "ego" : "sensor";
    }
    if (clouds_frame_ != "ego" && clouds_frame_ != "sensor") {
      throw ConfigError(o_.bag + ": clouds frame must be ego or sensor, not '" + clouds_frame_ +
                        "'");
    }
    rec_.clouds_in_ego_frame = clouds_frame_ == "ego";
    if (!have_sensor_) {
      for (const auto& tf : statics_) {
        if (tf.header.frame_id == ego_frame_ &&
            (tf.child_frame_id == cloud_frame_id || rec_.clouds_in_ego_frame)) {
          sensor_ = tf.transform;
          have_sensor_ = true;
          break;
        }
      }
    }
    if (!have_sensor_) {
      throw ConfigError(o_.bag + ": sensor mounting unknown (no /tf_static " + ego_frame_ + " -> " +
                        cloud_frame_id + "; give --sensor-pose or sensor: in the bag manifest)");
    }
    rec_.sensor_pose_ego = sensor_;
  }

  /// One frame per cloud, posed and given a speed from the poses; accelerations by central
  /// differences of the frame speeds.
  void addFrames() {
    for (std::size_t i = 0; i < clouds_.size(); ++i) {
      const CloudMessage& c = clouds_[i];
      RecordingFrame f;
      f.index = i;
      f.cloud_file = c.what;
      f.stamp_s = static_cast<double>(c.stamp_ns) * 1e-9;
      if (!rec_.frames.empty() && f.stamp_s <= rec_.frames.back().stamp_s) {
        throw InputError(c.what + ": cloud stamp repeats the previous cloud's");
      }
      f.ego_pose_map = services::interpolatePose(poses_, f.stamp_s, tolerance_s_,
                                                 c.what + " (poses " + pose_topic_ + ")");
      f.yaw_rad = yawOf(f.ego_pose_map);
      f.speed_mps = any_twist_ ? speedAt(poses_, f.stamp_s) : segmentSpeed(poses_, f.stamp_s);
      f.load_cloud = [data = c.data, what = c.what] {
        return decodePointCloud(decodePointCloud2Message(*data, what), what).cloud;
      };
      rec_.frames.push_back(std::move(f));
    }
    auto& fr = rec_.frames;
    if (fr.size() >= 2) {
      for (std::size_t k = 0; k < fr.size(); ++k) {
        const std::size_t a = k == 0 ? 0 : k - 1;
        const std::size_t b = k + 1 < fr.size() ? k + 1 : k;
        fr[k].accel_mps2 = (fr[b].speed_mps - fr[a].speed_mps) / (fr[b].stamp_s - fr[a].stamp_s);
      }
    }
  }

  const BagInputOptions& o_;
  BagReader reader_;
  const BagInfo& info_;
  Recording rec_;
  std::string manifest_;
  std::string cloud_topic_;
  std::string pose_topic_;
  std::string clouds_frame_;
  std::string ego_frame_ = "base_link";
  std::string map_frame_ = "map";
  double tolerance_s_ = 0.01;
  bool have_lane_map_ = false;
  // A flag + value, not std::optional: GCC 12 warns maybe-uninitialized on optional<Isometry3d>.
  bool have_sensor_;
  Eigen::Isometry3d sensor_;
  bool odometry_ = false;
  std::vector<CloudMessage> clouds_;
  std::vector<StampedPose> poses_;
  std::vector<TransformStamped> statics_;
  bool any_twist_ = false;
};

}  // namespace

Recording loadBagRecording(const BagInputOptions& o) { return BagLoader(o).load(); }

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
  // The one lane_map schema (scene.hpp), as the readers read it back.
  y << YAML::Key << "lane_map" << YAML::Value
    << YAML::Load(services::laneMapSectionYaml(rec.lane_map));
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
