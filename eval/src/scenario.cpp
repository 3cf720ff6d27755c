#include "srq/eval/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "srq/base/errors.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::eval {
namespace {
constexpr double kKphToMps = 1.0 / 3.6;
constexpr double kDegToRad = std::numbers::pi / 180.0;
// Most segments of an arc lane: a full circle at 0.1 deg is 3600.
constexpr double kMaxArcSegments = 10000.0;

std::vector<Position2d> readPoints(config::Section& sec, const std::string& key) {
  const auto raw = sec.require<std::vector<std::vector<double>>>(key);
  std::vector<Position2d> pts;
  for (const auto& p : raw) {
    if (p.size() != 2 || !std::isfinite(p[0]) || !std::isfinite(p[1])) {
      sec.fail(key, "every point must be [x, y] with finite numbers");
    }
    pts.emplace_back(p[0], p[1]);
  }
  return pts;
}

Position2d readPoint(config::Section& sec, const std::string& key) {
  const auto p = sec.require<std::vector<double>>(key);
  if (p.size() != 2 || !std::isfinite(p[0]) || !std::isfinite(p[1])) {
    sec.fail(key, "must be [x, y] with finite numbers");
  }
  return {p[0], p[1]};
}

// Arc lane geometry: points on a circle from start_deg to end_deg (either direction).
std::vector<Position2d> readArc(config::Section& arc) {
  const Position2d c = readPoint(arc, "center");
  const auto r = arc.require<double>("radius_m");
  const auto a0 = arc.require<double>("start_deg");
  const auto a1 = arc.require<double>("end_deg");
  double step = 5.0;
  arc.get("step_deg", step);
  arc.finish();
  if (!(r > 0.0) || !(step > 0.0) || !std::isfinite(r)) {
    arc.fail("radius_m", "radius_m and step_deg must be finite and > 0");
  }
  // The point count is checked as a double first: a sweep of 1e300 deg or a step of 1e-9 deg
  // would overflow the int (undefined) or allocate without bound.
  const double segments = std::ceil(std::abs(a1 - a0) / step);
  if (!(segments <= kMaxArcSegments)) {
    arc.fail("end_deg", "start_deg .. end_deg at step_deg needs more than " +
                            std::to_string(static_cast<int>(kMaxArcSegments)) +
                            " points (or is not finite)");
  }
  const int n = std::max(2, static_cast<int>(segments) + 1);
  std::vector<Position2d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = (a0 + (a1 - a0) * i / (n - 1)) * kDegToRad;
    pts.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return pts;
}

Lane readLane(config::Section& sec) {
  Lane lane;
  lane.id = sec.require<LaneId>("id");
  std::vector<Position2d> pts;
  if (sec.has("points") == sec.has("arc")) {
    sec.fail("points", "give exactly one of points or arc");
  }
  if (sec.has("points")) {
    pts = readPoints(sec, "points");
  } else {
    config::Section arc = sec.child("arc");
    pts = readArc(arc);
  }
  try {
    lane.centerline = Polyline(pts);
  } catch (const Error& e) {
    sec.fail("points", e.what());
  }
  sec.get("width_m", lane.width_m);
  if (sec.has("speed_limit_kph")) {
    lane.speed_limit_mps = sec.require<double>("speed_limit_kph") * kKphToMps;
  }
  sec.get("speed_limit_mps", lane.speed_limit_mps);
  sec.get("successors", lane.successors);
  sec.get("intersection", lane.is_intersection);
  sec.finish();
  return lane;
}

// A path from a chain of lanes (as a route) or from explicit points.
Polyline readPath(config::Section& sec, const LaneMap& map, double* road_speed_mps) {
  if (sec.has("lanes") == sec.has("path")) {
    sec.fail("lanes", "give exactly one of lanes or path");
  }
  if (sec.has("lanes")) {
    const auto ids = sec.require<std::vector<LaneId>>("lanes");
    Route r;
    try {
      r = Route::build(map, ids);
    } catch (const RouteError& e) {
      sec.fail("lanes", e.what());
    }
    if (road_speed_mps != nullptr) {
      *road_speed_mps = r.speedLimitAt(0.0);
    }
    return r.path();
  }
  try {
    return Polyline(readPoints(sec, "path"));
  } catch (const InvalidArgument& e) {
    sec.fail("path", e.what());
  }
}

void readRange(config::Section& sec, const std::string& key, double& lo, double& hi) {
  if (!sec.has(key)) {
    return;
  }
  const auto v = sec.require<std::vector<double>>(key);
  if (v.size() != 2 || !(v[0] <= v[1])) {
    sec.fail(key, "must be [min, max] with min <= max");
  }
  lo = v[0];
  hi = v[1];
}

ConvexPrism readShape(config::Section& sec) {
  ConvexPrism prism;
  if (sec.has("polygon") == sec.has("box")) {
    sec.fail("polygon", "give exactly one of polygon or box");
  }
  prism.height_m = sec.require<double>("height_m");
  if (sec.has("polygon")) {
    prism.polygon_m = toCcw(readPoints(sec, "polygon"));
    if (!isConvexCcw(prism.polygon_m)) {
      sec.fail("polygon", "must be convex (split concave buildings into convex parts)");
    }
  } else {
    config::Section b = sec.child("box");
    OrientedBox box;
    box.center_m = readPoint(b, "center");
    double yaw_deg = 0.0;
    b.get("yaw_deg", yaw_deg);
    box.yaw_rad = yaw_deg * kDegToRad;
    box.length_m = b.require<double>("length_m");
    box.width_m = b.require<double>("width_m");
    b.finish();
    prism.polygon_m = box.corners();
  }
  if (!(prism.height_m > 0.0)) {
    sec.fail("height_m", "must be > 0");
  }
  return prism;
}

// The ego section: its route on the scenario's lanes, start and goal, size and sensor mount.
void readEgo(config::Section& ego, Scenario& sc) {
  sc.ego.route_lanes = ego.require<std::vector<LaneId>>("route");
  ego.get("start_s_m", sc.ego.start_s_m);
  if (ego.has("start_speed_kph")) {
    sc.ego.start_speed_mps = ego.require<double>("start_speed_kph") * kKphToMps;
  }
  ego.get("start_speed_mps", sc.ego.start_speed_mps);
  sc.ego.goal_s_m = ego.require<double>("goal_s_m");
  SRQ_SECTION_GET(ego, sc.ego, length_m, width_m, sensor_height_m, sensor_forward_m);
  if (ego.has("stop_line_s_m")) {
    sc.ego.stop_line_s_m = ego.require<double>("stop_line_s_m");
  }
  ego.get("stop_dwell_s", sc.ego.stop_dwell_s);
  try {
    sc.route = Route::build(sc.lanes, sc.ego.route_lanes);
  } catch (const RouteError& e) {
    ego.fail("route", e.what());
  }
  if (!(sc.ego.goal_s_m > sc.ego.start_s_m) || sc.ego.goal_s_m > sc.route.length_m()) {
    ego.fail("goal_s_m", "must lie after start_s_m and on the route (length " +
                             std::to_string(sc.route.length_m()) + " m)");
  }
  // The ego's front starts before the stop line and the goal lies beyond it.
  if (sc.ego.stop_line_s_m && !(*sc.ego.stop_line_s_m > sc.ego.start_s_m + 0.5 * sc.ego.length_m &&
                                *sc.ego.stop_line_s_m < sc.ego.goal_s_m)) {
    ego.fail("stop_line_s_m", "must lie between the ego's front at the start and goal_s_m");
  }
  if (!(sc.ego.stop_dwell_s >= 0.0 && sc.ego.stop_dwell_s <= 60.0)) {
    ego.fail("stop_dwell_s", "must be in [0, 60] s");
  }
  ego.finish();
}

// One entry of occluders.
Occluder readOccluder(config::Section& o) {
  Occluder occ;
  occ.name = o.require<std::string>("name");
  occ.prism = readShape(o);
  o.finish();
  return occ;
}

// One entry of vehicles: scripted traffic at constant speed along its path.
ScriptedVehicle readVehicle(config::Section& v, const LaneMap& lanes) {
  ScriptedVehicle sv;
  sv.name = v.require<std::string>("name");
  sv.path = readPath(v, lanes, nullptr);
  SRQ_SECTION_GET(v, sv, start_u_m, speed_mps, length_m, width_m, height_m);
  v.finish();
  return sv;
}

// One entry of occluded_agents, with the paper's speed ranges as defaults.
OccludedAgentSpec readAgent(config::Section& a, const LaneMap& lanes) {
  OccludedAgentSpec spec;
  spec.name = a.require<std::string>("name");
  const auto type = a.require<std::string>("type");
  if (type == "vehicle") {
    spec.type = AgentType::kVehicle;
  } else if (type == "pedestrian") {
    spec.type = AgentType::kPedestrian;
    spec.length_m = 0.5;
    spec.width_m = 0.5;
    spec.height_m = 1.7;
  } else {
    a.fail("type", "must be vehicle or pedestrian, not '" + type + "'");
  }
  double road_speed_mps = 0.0;
  spec.path = readPath(a, lanes, &road_speed_mps);
  if (spec.type == AgentType::kVehicle) {
    if (road_speed_mps <= 0.0 && !a.has("speed_range_mps")) {
      a.fail("speed_range_mps", "is required for a vehicle given by path (no road speed)");
    }
    // Paper V: uniform in [v_road, 1.5 v_road].
    spec.speed_min_mps = road_speed_mps;
    spec.speed_max_mps = 1.5 * road_speed_mps;
  } else {
    // Paper V: uniform in [4, 6] km/h.
    spec.speed_min_mps = 4.0 * kKphToMps;
    spec.speed_max_mps = 6.0 * kKphToMps;
  }
  readRange(a, "speed_range_mps", spec.speed_min_mps, spec.speed_max_mps);
  readRange(a, "meet_offset_s", spec.meet_offset_min_s, spec.meet_offset_max_s);
  spec.trigger_ego_s_m = a.require<double>("trigger_ego_s_m");
  SRQ_SECTION_GET(a, spec, length_m, width_m, height_m);
  if (!(spec.speed_min_mps > 0.0)) {
    a.fail("speed_range_mps", "speeds must be > 0");
  }
  a.finish();
  return spec;
}
}  // namespace

Scenario parseScenario(config::Section& root) {
  Scenario sc;
  sc.source = root.file();
  sc.name = root.require<std::string>("name");
  SRQ_SECTION_GET(root, sc, description, paper_scenario, time_limit_s);
  if (!(sc.time_limit_s > 0.0)) {
    root.fail("time_limit_s", "must be > 0");
  }
  std::vector<Lane> lanes;
  for (config::Section& l : root.children("lanes")) {
    lanes.push_back(readLane(l));
  }
  sc.lanes = LaneMap(std::move(lanes), root.file());

  config::Section ego = root.child("ego");
  readEgo(ego, sc);

  for (config::Section& o : root.children("occluders")) {
    sc.occluders.push_back(readOccluder(o));
  }
  for (config::Section& v : root.children("vehicles")) {
    sc.vehicles.push_back(readVehicle(v, sc.lanes));
  }
  for (config::Section& a : root.children("occluded_agents")) {
    sc.agents.push_back(readAgent(a, sc.lanes));
  }
  root.finish();
  return sc;
}

Scenario loadScenario(const std::string& file) {
  config::Section root = config::Section::fromFile(file);
  return parseScenario(root);
}

std::vector<std::string> listScenarioFiles(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw IoError(dir + ": not a directory of scenario files");
  }
  std::vector<std::string> files;
  fs::directory_iterator listing(dir, ec);
  if (ec) {
    throw IoError(dir + ": cannot list directory (" + ec.message() + ")");
  }
  for (const auto& e : listing) {
    if (e.is_regular_file(ec) && e.path().extension() == ".yaml") {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace srq::eval
