#include "srq/services/recording.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "srq/mapping/cloud_io.hpp"
#include "srq/risk/errors.hpp"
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
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double x = 0, y = 0, z = 0;
  sec.get("x", x);
  sec.get("y", y);
  sec.get("z", z);
  pose.translation() = Eigen::Vector3d(x, y, z);
  if (sec.has("qw") || sec.has("qx") || sec.has("qy") || sec.has("qz")) {
    Eigen::Quaterniond q(sec.require<double>("qw"), sec.require<double>("qx"),
                         sec.require<double>("qy"), sec.require<double>("qz"));
    if (q.norm() < 1e-6) {
      sec.fail("qw", "zero quaternion");
    }
    pose.linear() = q.normalized().toRotationMatrix();
  } else {
    double roll = 0, pitch = 0, yaw = 0;
    sec.get("roll", roll);
    sec.get("pitch", pitch);
    sec.get("yaw", yaw);
    pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  }
  return pose;
}

std::string resolve(const fs::path& base, const std::string& rel) {
  const fs::path p(rel);
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

std::string requireFile(config::Section& sec, const fs::path& base, const std::string& key) {
  const std::string path = resolve(base, sec.require<std::string>(key));
  if (!fs::is_regular_file(path)) {
    sec.fail(key, "no such file: " + path);
  }
  return path;
}

double yawOf(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d fwd = pose.linear() * Eigen::Vector3d::UnitX();
  return std::atan2(fwd.y(), fwd.x());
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

mapping::PointCloud RecordingFrame::loadCloud() const {
  if (load_cloud) {
    return load_cloud();
  }
  return mapping::readCloud(cloud_file, *mapping::cloudFormatFromName(format));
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

LaneMapSource readLaneMapSection(config::Section& lm, const std::string& base_dir) {
  const fs::path base(base_dir);
  LaneMapSource src;
  src.file = requireFile(lm, base, "file");
  src.format = lm.require<std::string>("format");
  if (src.format != "yaml" && src.format != "lanelet2" && src.format != "av2") {
    lm.fail("format", "must be yaml, lanelet2 or av2, not '" + src.format + "'");
  }
  if (lm.has("origin")) {
    config::Section origin = lm.child("origin");
    src.origin_lat_deg = origin.require<double>("lat");
    src.origin_lon_deg = origin.require<double>("lon");
    origin.finish();
  } else if (src.format == "lanelet2") {
    lm.fail("origin", "is required for format lanelet2 ({lat: .., lon: ..} [deg])");
  }
  lm.finish();
  return src;
}

Eigen::Isometry3d readSensorSection(config::Section& sensor, const std::string& base_dir) {
  const fs::path base(base_dir);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (sensor.has("file")) {
    const std::string file = requireFile(sensor, base, "file");
    const std::string name = sensor.require<std::string>("name");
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

Recording loadRecording(const std::string& path) {
  fs::path manifest(path);
  if (fs::is_directory(manifest)) {
    manifest /= "recording.yaml";
  }
  if (!fs::is_regular_file(manifest)) {
    throw IoError(manifest.string() + ": no recording manifest (expected recording.yaml)");
  }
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

  // Poses and optional speeds.
  config::Section poses_sec = root.child("poses");
  const std::string poses_file = requireFile(poses_sec, base, "file");
  double tolerance_s = 0.01;
  poses_sec.get("tolerance_s", tolerance_s);
  if (!(tolerance_s >= 0.0)) {
    poses_sec.fail("tolerance_s", "must be >= 0");
  }
  poses_sec.finish();
  const std::vector<StampedPose> poses = readPoseCsv(poses_file);

  std::vector<StampedPose> speeds;  // only stamp + speed/accel used
  bool have_speeds = poses.front().speed_mps.has_value();
  std::string speeds_file;
  if (root.has("speeds")) {
    config::Section sp = root.child("speeds");
    speeds_file = requireFile(sp, base, "file");
    sp.finish();
    const CsvTable t = readCsv(speeds_file);
    const auto c = t.column({"speed_mps"});
    if (!c) {
      throw ParseError(speeds_file + ": no speed_mps column");
    }
    const auto ca = t.column({"accel_mps2"});
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      StampedPose s;
      s.stamp_s = stampOf(t, r);
      s.speed_mps = t.number(r, *c);
      if (ca) {
        s.accel_mps2 = t.number(r, *ca);
      }
      if (!speeds.empty() && s.stamp_s <= speeds.back().stamp_s) {
        throw ParseError(speeds_file + ": line " + std::to_string(t.line_numbers[r]) +
                         ": stamps must be strictly increasing");
      }
      speeds.push_back(s);
    }
    if (speeds.empty()) {
      throw ParseError(speeds_file + ": no rows");
    }
    have_speeds = true;
  } else if (have_speeds) {
    speeds = poses;
  }

  // Frames.
  config::Section clouds = root.child("clouds");
  std::string default_format = "kitti";
  clouds.get("format", default_format);
  std::string cloud_frame = "sensor";
  clouds.get("frame", cloud_frame);
  if (cloud_frame != "sensor" && cloud_frame != "ego") {
    clouds.fail("frame", "must be sensor or ego, not '" + cloud_frame + "'");
  }
  rec.clouds_in_ego_frame = cloud_frame == "ego";
  auto check_format = [](config::Section& s, const std::string& key, const std::string& f) {
    if (f != "kitti" && f != "kitti5" && f != "pcd") {
      s.fail(key, "must be kitti, kitti5 or pcd, not '" + f + "'");
    }
  };
  check_format(clouds, "format", default_format);
  auto files = clouds.children("files");
  if (files.empty()) {
    clouds.fail("files", "must list at least one cloud");
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    config::Section& fsec = files[i];
    RecordingFrame f;
    f.index = i;
    f.cloud_file = resolve(base, fsec.require<std::string>("file"));
    if (!fs::is_regular_file(f.cloud_file)) {
      fsec.fail("file", "no such file: " + f.cloud_file);
    }
    f.format = default_format;
    fsec.get("format", f.format);
    check_format(fsec, "format", f.format);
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
    f.ego_pose_map =
        interpolatePose(poses, f.stamp_s, tolerance_s, what + " (poses " + poses_file + ")");
    f.yaw_rad = yawOf(f.ego_pose_map);
    rec.frames.push_back(f);
  }
  clouds.finish();
  root.finish();

  // Speeds: given (interpolated linearly, clamped) or derived from the pose segments.
  for (auto& f : rec.frames) {
    if (have_speeds) {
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
        throw ValidationError((speeds_file.empty() ? poses_file : speeds_file) +
                              ": negative speed_mps");
      }
    } else if (poses.size() >= 2) {
      const std::size_t i = segmentOf(poses, f.stamp_s);
      const Eigen::Vector3d d = poses[i + 1].pose.translation() - poses[i].pose.translation();
      f.speed_mps = d.head<2>().norm() / (poses[i + 1].stamp_s - poses[i].stamp_s);
    }
  }
  const bool have_accel = have_speeds && speeds.front().accel_mps2.has_value();
  if (!have_accel && rec.frames.size() >= 2) {
    const auto& fr = rec.frames;
    for (std::size_t k = 0; k < fr.size(); ++k) {
      const std::size_t a = k == 0 ? 0 : k - 1;
      const std::size_t b = k + 1 < fr.size() ? k + 1 : k;
      rec.frames[k].accel_mps2 =
          (fr[b].speed_mps - fr[a].speed_mps) / (fr[b].stamp_s - fr[a].stamp_s);
    }
  }
  return rec;
}

}  // namespace srq::services
