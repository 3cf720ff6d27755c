#include "srq/services/recording.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "srq/base/errors.hpp"
#include "srq/base/point_cloud.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/services/files.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::services {
namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) {
    return "";
  }
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    out.push_back(trim(cell));
  }
  if (!line.empty() && line.back() == ',') {
    out.emplace_back();
  }
  return out;
}

/// A CSV with a header row; cells looked up by column name.
struct CsvTable {
  std::string file;
  std::map<std::string, std::size_t> columns;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::size_t> line_numbers;

  std::optional<std::size_t> column(std::initializer_list<const char*> names) const {
    for (const char* n : names) {
      auto it = columns.find(n);
      if (it != columns.end()) {
        return it->second;
      }
    }
    return std::nullopt;
  }
  double number(std::size_t row, std::size_t col) const {
    const std::string& cell = rows[row][col];
    try {
      std::size_t used = 0;
      const double v = std::stod(cell, &used);
      if (used != cell.size() || !std::isfinite(v)) {
        throw std::invalid_argument("trailing");
      }
      return v;
    } catch (const std::exception&) {
      throw ParseError(file + ": line " + std::to_string(line_numbers[row]) + ": '" + cell +
                       "' is not a finite number");
    }
  }
  std::int64_t integer(std::size_t row, std::size_t col) const {
    const std::string& cell = rows[row][col];
    try {
      std::size_t used = 0;
      const long long v = std::stoll(cell, &used);
      if (used != cell.size()) {
        throw std::invalid_argument("trailing");
      }
      return v;
    } catch (const std::exception&) {
      throw ParseError(file + ": line " + std::to_string(line_numbers[row]) + ": '" + cell +
                       "' is not an integer");
    }
  }
};

CsvTable readCsv(const std::string& file) {
  std::ifstream in(file);
  if (!in) {
    throw IoError(file + ": cannot open file");
  }
  CsvTable t;
  t.file = file;
  std::string line;
  std::size_t line_no = 0;
  bool header = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty() || trim(line)[0] == '#') {
      continue;
    }
    auto cells = splitCsv(line);
    if (header) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        // A repeated name would map to its last index while rows are checked against the number
        // of distinct names: a short row would then be read past its end.
        if (!t.columns.emplace(cells[i], i).second) {
          throw ParseError(file + ": line " + std::to_string(line_no) + ": column '" + cells[i] +
                           "' appears twice in the header");
        }
      }
      header = false;
      continue;
    }
    if (cells.size() != t.columns.size()) {
      throw ParseError(file + ": line " + std::to_string(line_no) + ": " +
                       std::to_string(cells.size()) + " cells, header has " +
                       std::to_string(t.columns.size()));
    }
    t.rows.push_back(std::move(cells));
    t.line_numbers.push_back(line_no);
  }
  if (header) {
    throw ParseError(file + ": empty file (expected a header row)");
  }
  return t;
}

double stampOf(const CsvTable& t, std::size_t row) {
  if (auto c = t.column({"stamp_s"})) {
    return t.number(row, *c);
  }
  if (auto c = t.column({"stamp_ns", "timestamp_ns"})) {
    return static_cast<double>(t.integer(row, *c)) * 1e-9;
  }
  throw ParseError(t.file + ": no stamp column (stamp_s, stamp_ns or timestamp_ns)");
}

/// Position and orientation from a row with x,y,z|tx_m,.. and qw..|roll,pitch,yaw columns.
Eigen::Isometry3d poseOfRow(const CsvTable& t, std::size_t row) {
  const auto cx = t.column({"x", "tx_m"});
  const auto cy = t.column({"y", "ty_m"});
  const auto cz = t.column({"z", "tz_m"});
  if (!cx || !cy || !cz) {
    throw ParseError(t.file + ": missing position columns (x,y,z or tx_m,ty_m,tz_m)");
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(t.number(row, *cx), t.number(row, *cy), t.number(row, *cz));
  const auto qw = t.column({"qw"});
  const auto qx = t.column({"qx"});
  const auto qy = t.column({"qy"});
  const auto qz = t.column({"qz"});
  const auto roll = t.column({"roll"});
  const auto pitch = t.column({"pitch"});
  const auto yaw = t.column({"yaw"});
  if (qw && qx && qy && qz) {
    Eigen::Quaterniond q(t.number(row, *qw), t.number(row, *qx), t.number(row, *qy),
                         t.number(row, *qz));
    if (q.norm() < 1e-6) {
      throw ParseError(t.file + ": line " + std::to_string(t.line_numbers[row]) +
                       ": zero quaternion");
    }
    pose.linear() = q.normalized().toRotationMatrix();
  } else if (roll && pitch && yaw) {
    pose.linear() = (Eigen::AngleAxisd(t.number(row, *yaw), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(t.number(row, *pitch), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(t.number(row, *roll), Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  } else {
    throw ParseError(t.file + ": missing orientation columns (qw,qx,qy,qz or roll,pitch,yaw)");
  }
  return pose;
}

/// Inline pose in a manifest section: x, y, z and either qw..qz or roll, pitch, yaw.
Eigen::Isometry3d poseOfSection(config::Section& sec) {
  double x = 0;
  double y = 0;
  double z = 0;
  sec.get("x", x);
  sec.get("y", y);
  sec.get("z", z);
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    sec.fail("x/y/z", "must be finite");
  }
  if (sec.has("qw") || sec.has("qx") || sec.has("qy") || sec.has("qz")) {
    Eigen::Quaterniond q(sec.require<double>("qw"), sec.require<double>("qx"),
                         sec.require<double>("qy"), sec.require<double>("qz"));
    if (!q.coeffs().allFinite() || q.norm() < 1e-6) {
      sec.fail("qw", "not a rotation (zero or non-finite quaternion)");
    }
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = q.normalized().toRotationMatrix();
    pose.translation() = Eigen::Vector3d(x, y, z);
    return pose;
  }
  double roll = 0;
  double pitch = 0;
  double yaw = 0;
  sec.get("roll", roll);
  sec.get("pitch", pitch);
  sec.get("yaw", yaw);
  if (!std::isfinite(roll) || !std::isfinite(pitch) || !std::isfinite(yaw)) {
    sec.fail("roll/pitch/yaw", "must be finite");
  }
  return srq::poseFromXyzRpy(x, y, z, roll, pitch, yaw);
}

/// Index i of the pose segment [i, i+1] containing t (clamped to the ends).
std::size_t segmentOf(const std::vector<StampedPose>& poses, double t_s) {
  const auto it = std::upper_bound(poses.begin(), poses.end(), t_s,
                                   [](double t, const StampedPose& p) { return t < p.stamp_s; });
  const std::size_t hi = static_cast<std::size_t>(it - poses.begin());
  if (hi == 0) {
    return 0;
  }
  return std::min(hi - 1, poses.size() - 2);
}

}  // namespace

std::vector<StampedPose> readPoseCsv(const std::string& file) {
  const CsvTable t = readCsv(file);
  std::vector<StampedPose> out;
  const auto speed = t.column({"speed_mps"});
  const auto accel = t.column({"accel_mps2"});
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    StampedPose p;
    p.stamp_s = stampOf(t, r);
    p.pose = poseOfRow(t, r);
    if (speed) {
      p.speed_mps = t.number(r, *speed);
    }
    if (accel) {
      p.accel_mps2 = t.number(r, *accel);
    }
    if (!out.empty() && p.stamp_s <= out.back().stamp_s) {
      throw ParseError(file + ": line " + std::to_string(t.line_numbers[r]) +
                       ": stamps must be strictly increasing");
    }
    out.push_back(p);
  }
  if (out.empty()) {
    throw ParseError(file + ": no pose rows");
  }
  return out;
}

Eigen::Isometry3d interpolatePose(const std::vector<StampedPose>& poses, double t_s,
                                  double tolerance_s, const std::string& what) {
  if (poses.empty()) {
    throw InputError(what + ": no poses");
  }
  const double t0 = poses.front().stamp_s;
  const double t1 = poses.back().stamp_s;
  if (t_s < t0 - tolerance_s || t_s > t1 + tolerance_s) {
    std::ostringstream os;
    os.precision(15);
    os << what << ": stamp " << t_s << " s lies outside the poses' span [" << t0 << ", " << t1
       << "] s by more than " << tolerance_s << " s";
    throw InputError(os.str());
  }
  if (poses.size() == 1 || t_s <= t0) {
    return poses.front().pose;
  }
  if (t_s >= t1) {
    return poses.back().pose;
  }
  const std::size_t i = segmentOf(poses, t_s);
  const auto& a = poses[i];
  const auto& b = poses[i + 1];
  const double u = (t_s - a.stamp_s) / (b.stamp_s - a.stamp_s);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = (1.0 - u) * a.pose.translation() + u * b.pose.translation();
  const Eigen::Quaterniond qa(a.pose.linear());
  const Eigen::Quaterniond qb(b.pose.linear());
  out.linear() = qa.slerp(u, qb).toRotationMatrix();
  return out;
}

srq::PointCloud RecordingFrame::loadCloud() const {
  if (load_cloud) {
    return load_cloud();
  }
  return mapping::readCloud(cloud_file, format);
}

Eigen::Isometry3d Recording::cloudPoseMap(const RecordingFrame& f) const {
  return clouds_in_ego_frame ? f.ego_pose_map : f.ego_pose_map * sensor_pose_ego;
}

Position3d Recording::sensorOriginCloud() const {
  return clouds_in_ego_frame ? Position3d(sensor_pose_ego.translation()) : Position3d::Zero();
}

risk::EgoState Recording::egoState(const RecordingFrame& f) const {
  risk::EgoState ego;
  const Eigen::Vector3d centre = f.ego_pose_map * Eigen::Vector3d(ego_center_x_m, 0.0, 0.0);
  ego.position_m = centre.head<2>();
  ego.yaw_rad = f.yaw_rad;
  ego.speed_mps = f.speed_mps;
  ego.accel_mps2 = f.accel_mps2;
  ego.length_m = ego_length_m;
  ego.width_m = ego_width_m;
  return ego;
}

void readEgoFootprint(config::Section& ego, Recording& rec) {
  ego.get("length_m", rec.ego_length_m);
  ego.get("width_m", rec.ego_width_m);
  ego.get("center_x_m", rec.ego_center_x_m);
  if (!(rec.ego_length_m > 0.0)) {
    ego.fail("length_m", "must be > 0");
  }
  if (!(rec.ego_width_m > 0.0)) {
    ego.fail("width_m", "must be > 0");
  }
  if (!std::isfinite(rec.ego_center_x_m)) {
    ego.fail("center_x_m", "must be finite");
  }
  ego.finish();
}

Eigen::Isometry3d readSensorSection(config::Section& sensor, const std::string& base_dir) {
  const fs::path base(base_dir);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (sensor.has("file")) {
    const std::string file = sensor.requireFile(base, "file");
    const auto name = sensor.require<std::string>("name");
    const CsvTable t = readCsv(file);
    const auto col = t.column({"sensor_name", "name"});
    if (!col) {
      throw ParseError(file + ": no sensor_name column");
    }
    bool found = false;
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      if (t.rows[r][*col] == name) {
        pose = poseOfRow(t, r);
        found = true;
        break;
      }
    }
    if (!found) {
      sensor.fail("name", "no row '" + name + "' in " + file);
    }
  } else {
    pose = poseOfSection(sensor);
  }
  sensor.finish();
  return pose;
}

void readRouteKey(config::Section& root, Recording& rec) {
  const YAML::Node node = root.raw("route");
  rec.route.clear();
  rec.route_auto = node.IsScalar() && node.Scalar() == "auto";
  if (rec.route_auto) {
    return;
  }
  if (!node.IsSequence()) {
    root.fail("route", "must be a list of lane ids or auto");
  }
  try {
    rec.route = node.as<std::vector<LaneId>>();
  } catch (const YAML::Exception& e) {
    root.fail("route", std::string("must be a list of lane ids or auto (") + e.msg + ")");
  }
  if (rec.route.empty()) {
    root.fail("route", "must name at least one lane id (or be auto)");
  }
}

RouteMatch resolveAutoRoute(Recording& rec, const LaneMap& map, const RouteMatchOptions& options) {
  if (rec.frames.empty()) {
    throw InputError(rec.manifest_file + ": route: auto needs frames with ego poses");
  }
  std::vector<RoutePose> poses;
  poses.reserve(rec.frames.size());
  for (const RecordingFrame& f : rec.frames) {
    const risk::EgoState ego = rec.egoState(f);
    poses.push_back(RoutePose{f.stamp_s, ego.position_m, ego.yaw_rad});
  }
  try {
    RouteMatch m = matchRoute(map, poses, options);
    rec.route = m.lane_ids;
    return m;
  } catch (const RouteError& e) {
    throw RouteError(rec.manifest_file + ": " + e.what());
  }
}

namespace {

/// The manifest of a recording given as its directory or as the file itself.
fs::path manifestPath(const std::string& path) {
  fs::path manifest(path);
  if (isDirectory(manifest)) {
    manifest /= "recording.yaml";
  }
  if (!isRegularFile(manifest)) {
    throw IoError(manifest.string() + ": no recording manifest (expected recording.yaml)");
  }
  return manifest;
}

/// The ego poses of a recording and how far outside them a frame's stamp may lie.
struct PoseTrack {
  std::string file;
  double tolerance_s = 0.01;
  std::vector<StampedPose> poses;
};

PoseTrack readPosesSection(config::Section& root, const fs::path& base) {
  config::Section sec = root.child("poses");
  PoseTrack track;
  track.file = sec.requireFile(base, "file");
  sec.get("tolerance_s", track.tolerance_s);
  if (!(track.tolerance_s >= 0.0)) {
    sec.fail("tolerance_s", "must be >= 0");
  }
  sec.finish();
  track.poses = readPoseCsv(track.file);
  return track;
}

/// Measured speeds (and optionally accelerations): a speeds file, else the pose file's own
/// columns, else none (samples empty).
struct SpeedTrack {
  std::string file;                  ///< empty when the speeds come from the pose file
  std::vector<StampedPose> samples;  ///< only stamp + speed/accel used
};

SpeedTrack readSpeedsSection(config::Section& root, const fs::path& base,
                             const std::vector<StampedPose>& poses) {
  SpeedTrack track;
  if (!root.has("speeds")) {
    if (poses.front().speed_mps.has_value()) {
      track.samples = poses;
    }
    return track;
  }
  config::Section sp = root.child("speeds");
  track.file = sp.requireFile(base, "file");
  sp.finish();
  const CsvTable t = readCsv(track.file);
  const auto c = t.column({"speed_mps"});
  if (!c) {
    throw ParseError(track.file + ": no speed_mps column");
  }
  const auto ca = t.column({"accel_mps2"});
  std::vector<StampedPose>& speeds = track.samples;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    StampedPose s;
    s.stamp_s = stampOf(t, r);
    s.speed_mps = t.number(r, *c);
    if (ca) {
      s.accel_mps2 = t.number(r, *ca);
    }
    if (!speeds.empty() && s.stamp_s <= speeds.back().stamp_s) {
      throw ParseError(track.file + ": line " + std::to_string(t.line_numbers[r]) +
                       ": stamps must be strictly increasing");
    }
    speeds.push_back(s);
  }
  if (speeds.empty()) {
    throw ParseError(track.file + ": no rows");
  }
  return track;
}

mapping::CloudFormat readCloudFormat(config::Section& s, mapping::CloudFormat fallback) {
  if (!s.has("format")) {
    return fallback;
  }
  const auto name = s.require<std::string>("format");
  const auto format = mapping::cloudFormatFromName(name);
  if (!format) {
    s.fail("format", "must be kitti, kitti5 or pcd, not '" + name + "'");
  }
  return *format;
}

/// One entry of clouds.files: its file, format and stamp, posed from the pose track.
RecordingFrame readCloudEntry(config::Section& fsec, const fs::path& base,
                              mapping::CloudFormat default_format, const Recording& rec,
                              const PoseTrack& poses) {
  RecordingFrame f;
  f.index = rec.frames.size();
  f.cloud_file = resolvePath(base, fsec.require<std::string>("file"));
  if (!isRegularFile(f.cloud_file)) {
    fsec.fail("file", "no such file: " + f.cloud_file);
  }
  f.format = readCloudFormat(fsec, default_format);
  if (fsec.has("stamp_ns")) {
    f.stamp_s = static_cast<double>(fsec.require<std::int64_t>("stamp_ns")) * 1e-9;
  } else if (fsec.has("stamp_s")) {
    f.stamp_s = fsec.require<double>("stamp_s");
  } else {
    fsec.fail("stamp_s", "is required (or stamp_ns)");
  }
  if (!rec.frames.empty() && f.stamp_s <= rec.frames.back().stamp_s) {
    fsec.fail("stamp_s", "stamps must be strictly increasing");
  }
  fsec.finish();
  const std::string what = rec.manifest_file + ": " + fsec.path();
  f.ego_pose_map = interpolatePose(poses.poses, f.stamp_s, poses.tolerance_s,
                                   what + " (poses " + poses.file + ")");
  f.yaw_rad = yawOf(f.ego_pose_map);
  return f;
}

/// The clouds section: the cloud frame and the frames, in stamp order.
void readCloudsSection(config::Section& root, const fs::path& base, const PoseTrack& poses,
                       Recording& rec) {
  config::Section clouds = root.child("clouds");
  const mapping::CloudFormat default_format = readCloudFormat(clouds, mapping::CloudFormat::kKitti);
  std::string cloud_frame = "sensor";
  clouds.get("frame", cloud_frame);
  if (cloud_frame != "sensor" && cloud_frame != "ego") {
    clouds.fail("frame", "must be sensor or ego, not '" + cloud_frame + "'");
  }
  rec.clouds_in_ego_frame = cloud_frame == "ego";
  auto files = clouds.children("files");
  if (files.empty()) {
    clouds.fail("files", "must list at least one cloud");
  }
  for (config::Section& fsec : files) {
    rec.frames.push_back(readCloudEntry(fsec, base, default_format, rec, poses));
  }
  clouds.finish();
}

/// Frame speeds: the measured ones (interpolated linearly, clamped to the ends) or, without
/// any, derived from the pose segments.
void assignSpeeds(const PoseTrack& poses, const SpeedTrack& measured, Recording& rec) {
  const std::vector<StampedPose>& speeds = measured.samples;
  for (auto& f : rec.frames) {
    if (!speeds.empty()) {
      if (speeds.size() == 1 || f.stamp_s <= speeds.front().stamp_s) {
        f.speed_mps = *speeds.front().speed_mps;
        f.accel_mps2 = speeds.front().accel_mps2.value_or(0.0);
      } else if (f.stamp_s >= speeds.back().stamp_s) {
        f.speed_mps = *speeds.back().speed_mps;
        f.accel_mps2 = speeds.back().accel_mps2.value_or(0.0);
      } else {
        const std::size_t i = segmentOf(speeds, f.stamp_s);
        const double u =
            (f.stamp_s - speeds[i].stamp_s) / (speeds[i + 1].stamp_s - speeds[i].stamp_s);
        f.speed_mps = (1 - u) * *speeds[i].speed_mps + u * *speeds[i + 1].speed_mps;
        f.accel_mps2 = (1 - u) * speeds[i].accel_mps2.value_or(0.0) +
                       u * speeds[i + 1].accel_mps2.value_or(0.0);
      }
      if (f.speed_mps < 0.0) {
        throw ValidationError((measured.file.empty() ? poses.file : measured.file) +
                              ": negative speed_mps");
      }
    } else if (poses.poses.size() >= 2) {
      const std::vector<StampedPose>& p = poses.poses;
      const std::size_t i = segmentOf(p, f.stamp_s);
      const Eigen::Vector3d d = p[i + 1].pose.translation() - p[i].pose.translation();
      f.speed_mps = d.head<2>().norm() / (p[i + 1].stamp_s - p[i].stamp_s);
    }
  }
}

/// Frame accelerations by central differences of the frame speeds (one-sided at the ends).
void differentiateSpeeds(Recording& rec) {
  if (rec.frames.size() < 2) {
    return;
  }
  auto& fr = rec.frames;
  for (std::size_t k = 0; k < fr.size(); ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1;
    const std::size_t b = k + 1 < fr.size() ? k + 1 : k;
    fr[k].accel_mps2 = (fr[b].speed_mps - fr[a].speed_mps) / (fr[b].stamp_s - fr[a].stamp_s);
  }
}

}  // namespace

Recording loadRecording(const std::string& path) {
  const fs::path manifest = manifestPath(path);
  const fs::path base = manifest.parent_path();
  config::Section root = config::Section::fromFile(manifest.string());
  Recording rec;
  rec.manifest_file = manifest.string();
  rec.name = base.filename().string();
  root.get("name", rec.name);

  // Lane map and route (the map itself is loaded by the caller).
  {
    config::Section lm = root.child("lane_map");
    rec.lane_map = readLaneMapSection(lm, base.string());
  }
  if (!root.has("route")) {
    root.fail("route", "is required (a list of lane ids, or auto)");
  }
  readRouteKey(root, rec);

  if (root.has("ego")) {
    config::Section ego = root.child("ego");
    readEgoFootprint(ego, rec);
  }

  // Sensor mounting.
  {
    config::Section sensor = root.child("sensor");
    rec.sensor_pose_ego = readSensorSection(sensor, base.string());
  }

  const PoseTrack poses = readPosesSection(root, base);
  const SpeedTrack speeds = readSpeedsSection(root, base, poses.poses);
  readCloudsSection(root, base, poses, rec);
  root.finish();

  assignSpeeds(poses, speeds, rec);
  if (speeds.samples.empty() || !speeds.samples.front().accel_mps2.has_value()) {
    differentiateSpeeds(rec);
  }
  return rec;
}

}  // namespace srq::services
