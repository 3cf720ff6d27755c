// `srq risk`: one risk assessment from a scenario file (lane map, route, ego state, clouds with
// poses or a ready visibility PGM + YAML, parameters). Writes risk.tiff (float32 RiskMap),
// risk.png (heatmap), route_risk.csv, nodes.csv, pvs.csv and prints a summary with stage timings.
//
// Scenario YAML, schema version 1 (README.md "Scenario files (srq risk)"; paths are relative to
// the scenario file; unknown keys are an error naming the key):
//
//   version: 1                      # required
//   description: "free text"        # optional
//   config: ../services/config/srq.yaml   # optional base config; its risk: and mapping:
//                                         # sections are read first (the rest is ignored)
//   lane_map:                       # the one lane_map schema (services/scene.hpp)
//     file: lanes.yaml              # required (`path`: deprecated)
//     format: yaml                  # optional: yaml | lanelet2 | av2 (default: from extension)
//     origin: {lat: 49.0, lon: 8.4} # lanelet2: projection origin [deg] (origin_lat_deg and
//                                   # origin_lon_deg: deprecated)
//   route: [1, 3]                   # required: lane ids, each a successor of the one before
//   ego:
//     position_m: [x, y]            # required [m] map frame
//     yaw_rad: 0.0                  # [rad] heading (default 0)
//     speed_mps: 5.0                # [m/s] (default 0)
//     accel_mps2: 0.0               # [m/s^2] (default 0)
//     length_m: 4.6                 # [m] footprint for the heatmap (default 4.6)
//     width_m: 1.9                  # [m] (default 1.9)
//   visibility:                     # required: exactly one of pgm_yaml or clouds
//     pgm_yaml: visibility.yaml     # map_server YAML + PGM written by `srq visibility`
//     clouds:                       # point clouds fused in order; the last one is the current scan
//       - path: 000000.bin
//         format: kitti             # kitti | kitti5 | pcd (default kitti)
//         pose:                     # T_map_cloud: xyz_m plus rpy_rad or quat_wxyz
//           xyz_m: [x, y, z]        # [m]
//           rpy_rad: [r, p, y]      # [rad] roll, pitch, yaw (default 0)
//           quat_wxyz: [w, x, y, z] # alternative to rpy_rad
//         sensor_origin_m: [0, 0, 0]  # [m] lidar origin in the cloud frame (default 0)
//     mapping: { ... }              # optional overrides of the mapping: section
//   risk: { ... }                   # optional overrides of the risk: section (keys as srq.yaml)
//   registration: { ... }           # optional overrides of the registration: section
//
// Before the risk stage the scene's registration is checked (risk/registration.hpp): a scenario
// whose ego, route, lanes and visibility do not line up is `misregistered`, is not assessed,
// gets risk.png (the raster and lanes, for diagnosis) and plan_input.yaml with that status (no
// route_risk.csv, nodes.csv, pvs.csv or risk.tiff; stale ones are removed) and exit status 4.
// Otherwise plan_input.yaml beside route_risk.csv carries what `srq plan` needs (plan_input.hpp).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "srq/base/clock.hpp"
#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/mapping/grid_io.hpp"
#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/risk/registration.hpp"
#include "srq/risk/risk_assessment.hpp"
#include "srq/services/cli_registry.hpp"
#include "srq/services/config.hpp"
#include "srq/services/config_mapping.hpp"
#include "srq/services/config_risk.hpp"
#include "srq/services/files.hpp"
#include "srq/services/heatmap.hpp"
#include "srq/services/plan_input.hpp"
#include "srq/services/scene.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct RiskArgs {
  std::string scenario;
  std::string out;
  std::string method = "srq";
  int pixels_per_cell = 2;
};

struct Scenario {
  std::string file;
  std::string description;
  services::LaneMapSource lane_map;
  std::string config_file;     ///< base config ("" = built-in defaults)
  services::SrqConfig config;  ///< base config with the scenario's overrides
  LaneMap map;
  Route route;
  std::vector<LaneId> route_ids;
  risk::EgoState ego;
  VisibilityGrid grid;          ///< the pedestrian raster (or the one raster of a PGM)
  VisibilityGrid grid_vehicle;  ///< from clouds: the vehicle raster; empty for a PGM
  std::string visibility_source;
  risk::RiskOptions risk;
  double load_map_ms = 0.0;
  double visibility_ms = 0.0;
  mapping::MappingStageTimes mapping_times;  // summed over clouds
  std::size_t clouds = 0;
};

std::vector<double> fixedVector(config::Section& sec, const std::string& key, std::size_t n,
                                bool required, std::vector<double> fallback = {}) {
  if (!sec.has(key)) {
    if (required) {
      sec.fail(key, "is required");
    }
    return fallback;
  }
  const auto v = sec.require<std::vector<double>>(key);
  if (v.size() != n) {
    sec.fail(key, "must have " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
  }
  for (double x : v) {
    if (!std::isfinite(x)) {
      sec.fail(key, "must be finite");
    }
  }
  return v;
}

srq::Pose3d readPose(config::Section& pose) {
  const auto xyz = fixedVector(pose, "xyz_m", 3, true);
  srq::Pose3d T = srq::Pose3d::Identity();
  if (pose.has("quat_wxyz")) {
    if (pose.has("rpy_rad")) {
      pose.fail("quat_wxyz", "give either rpy_rad or quat_wxyz, not both");
    }
    const auto q = fixedVector(pose, "quat_wxyz", 4, true);
    Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (quat.norm() < 1e-9) {
      pose.fail("quat_wxyz", "must not be zero");
    }
    T.linear() = quat.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  } else {
    const auto rpy = fixedVector(pose, "rpy_rad", 3, false, {0.0, 0.0, 0.0});
    T = srq::poseFromXyzRpy(xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]);
  }
  pose.finish();
  return T;
}

/// lane_map: the scene's lane map source (services/scene.hpp); loads the map.
void readLaneMapBlock(config::Section& root, const fs::path& base, Scenario& sc) {
  config::Section lm = root.child("lane_map");
  sc.lane_map = services::readLaneMapSection(lm, base.string());
  const auto t0 = Clock::now();
  sc.map = services::loadSceneLaneMap(sc.lane_map);
  sc.load_map_ms = msSince(t0);
}

void readRouteList(config::Section& root, Scenario& sc) {
  if (!root.has("route")) {
    root.fail("route", "is required");
  }
  const auto ids = root.require<std::vector<long long>>("route");
  sc.route_ids.assign(ids.begin(), ids.end());
  try {
    sc.route = Route::build(sc.map, sc.route_ids);
  } catch (const RouteError& e) {
    root.fail("route", e.what());
  }
}

void readEgoBlock(config::Section& root, Scenario& sc) {
  config::Section eg = root.child("ego");
  const auto p = fixedVector(eg, "position_m", 2, true);
  sc.ego.position_m = Position2d(p[0], p[1]);
  SRQ_SECTION_GET(eg, sc.ego, yaw_rad, speed_mps, accel_mps2, length_m, width_m);
  eg.finish();
  if (!(sc.ego.speed_mps >= 0.0) || !std::isfinite(sc.ego.speed_mps)) {
    eg.fail("speed_mps", "must be finite and >= 0");
  }
  if (!std::isfinite(sc.ego.yaw_rad) || !std::isfinite(sc.ego.accel_mps2)) {
    eg.fail("yaw_rad", "yaw_rad and accel_mps2 must be finite");
  }
}

/// One entry of visibility.clouds, read and fused into the pipeline; the rasters of the last one
/// are the scenario's.
void fuseCloud(config::Section& c, const fs::path& base, mapping::MappingPipeline& pipeline,
               Scenario& sc) {
  const std::string path = services::resolvePath(base, c.require<std::string>("path"));
  std::string fmt = "kitti";
  c.get("format", fmt);
  const auto format = mapping::cloudFormatFromName(fmt);
  if (!format) {
    c.fail("format", "'" + fmt + "' is not one of kitti, kitti5, pcd");
  }
  config::Section pose = c.child("pose");
  const srq::Pose3d T = readPose(pose);
  const auto origin = fixedVector(c, "sensor_origin_m", 3, false, {0.0, 0.0, 0.0});
  c.finish();
  const srq::PointCloud cloud = mapping::readCloud(path, *format);
  mapping::MappingFrameResult fr =
      pipeline.processFrame(cloud, T, Eigen::Vector3d(origin[0], origin[1], origin[2]));
  sc.mapping_times.preprocess_ms += fr.times.preprocess_ms;
  sc.mapping_times.octomap_ms += fr.times.octomap_ms;
  sc.mapping_times.raster_ms += fr.times.raster_ms;
  sc.mapping_times.total_ms += fr.times.total_ms;
  sc.grid = std::move(fr.visibility);
  sc.grid_vehicle = std::move(fr.visibility_vehicle);
  sc.visibility_source = path;
  ++sc.clouds;
}

/// visibility: a ready PGM, or clouds mapped with the config's mapping options and the
/// scenario's overrides.
void readVisibilityBlock(config::Section& root, const fs::path& base, Scenario& sc) {
  config::Section vs = root.child("visibility");
  const bool has_pgm = vs.has("pgm_yaml");
  const bool has_clouds = vs.has("clouds");
  if (has_pgm == has_clouds) {
    vs.fail(has_pgm ? "clouds" : "pgm_yaml",
            "give exactly one of visibility.pgm_yaml or visibility.clouds");
  }
  const auto t0 = Clock::now();
  if (has_pgm) {
    const std::string pgm = services::resolvePath(base, vs.require<std::string>("pgm_yaml"));
    sc.grid = mapping::readVisibilityPgm(pgm);
    sc.visibility_source = pgm;
  } else {
    mapping::MappingOptions mopt = sc.config.mapping;
    config::Section ms = vs.child("mapping");
    config::readMappingOptions(ms, mopt);
    auto clouds = vs.children("clouds");
    if (clouds.empty()) {
      vs.fail("clouds", "must list at least one cloud");
    }
    mapping::MappingPipeline pipeline(mopt);
    for (config::Section& c : clouds) {
      fuseCloud(c, base, pipeline, sc);
    }
  }
  vs.finish();
  sc.visibility_ms = msSince(t0);
}

Scenario loadScenario(const std::string& file) {
  Scenario sc;
  sc.file = file;
  const fs::path base = fs::path(file).parent_path();
  config::Section root = config::Section::fromFile(file);
  const int version = root.require<int>("version");
  if (version != 1) {
    root.fail("version", "must be 1, got " + std::to_string(version));
  }
  root.get("description", sc.description);

  if (root.has("config")) {
    sc.config_file = fs::absolute(services::resolvePath(base, root.require<std::string>("config")))
                         .lexically_normal();
    sc.config = services::loadConfig(sc.config_file);
  }
  sc.risk = sc.config.risk;
  readLaneMapBlock(root, base, sc);
  readRouteList(root, sc);
  readEgoBlock(root, sc);
  {  // risk overrides
    config::Section rs = root.child("risk");
    config::readRiskOptions(rs, sc.risk);
    sc.config.risk = sc.risk;
  }
  {  // registration overrides
    config::Section rg = root.child("registration");
    config::readRegistrationOptions(rg, sc.config.registration);
  }
  readVisibilityBlock(root, base, sc);
  root.finish();
  return sc;
}

void writeCsvFiles(const fs::path& out, const risk::RiskResult& r) {
  {
    std::ofstream f(out / "route_risk.csv");
    if (!f) {
      throw IoError((out / "route_risk.csv").string() + ": cannot write");
    }
    // Vehicle [m^2/s] and pedestrian [m^3/s] densities apart (different units, never added
    // by the limits); risk is their sum, kept as a summary column.
    f << "s_m,vehicle_risk,pedestrian_risk,risk\n";
    for (std::size_t k = 0; k < r.route_profile.size(); ++k) {
      f << r.route_profile.s_m[k] << ',' << r.route_profile.vehicle_risk[k] << ','
        << r.route_profile.pedestrian_risk[k] << ',' << r.route_profile.risk[k] << '\n';
    }
  }
  {
    std::ofstream f(out / "nodes.csv");
    if (!f) {
      throw IoError((out / "nodes.csv").string() + ": cannot write");
    }
    f << "lane_id,lane_s_m,x_m,y_m,route_s_m,route_d_m,transition,is_static,is_relevant,"
         "conflict_route_s_m\n";
    for (const auto& n : r.nodes) {
      f << n.lane_id << ',' << n.lane_s_m << ',' << n.position_m.x() << ',' << n.position_m.y()
        << ',' << n.route_s_m << ',' << n.route_d_m << ','
        << (n.transition == risk::NodeTransition::kOccludedToVisible ? "occluded_to_visible"
                                                                     : "visible_to_occluded")
        << ',' << (n.is_static ? 1 : 0) << ',' << (n.is_relevant ? 1 : 0) << ',';
      if (n.conflict_route_s_m) {
        f << *n.conflict_route_s_m;
      }
      f << '\n';
    }
  }
  {
    std::ofstream f(out / "pvs.csv");
    if (!f) {
      throw IoError((out / "pvs.csv").string() + ": cannot write");
    }
    f << "lane_id,s_start_m,s_end_m,length_m,conflict_route_s_m,conflict_x_m,conflict_y_m\n";
    for (const auto& p : r.dynamic_pvs) {
      f << p.lane_id << ',' << p.s_start_m << ',' << p.s_end_m << ',' << p.length_m() << ','
        << p.conflict_route_s_m << ',' << p.conflict_position_m.x() << ','
        << p.conflict_position_m.y() << '\n';
    }
  }
}

/// What `srq plan` reads beside route_risk.csv.
services::PlanInput planInput(const Scenario& sc, risk::RiskMethod method,
                              const risk::RegistrationCheck& reg, const risk::RiskResult* r) {
  services::PlanInput in;
  in.status = reg.ok() ? "ok" : "misregistered";
  in.reason = reg.reason;
  in.method = std::string(risk::toString(method));
  in.config = sc.config_file;
  in.lane_map = sc.lane_map;
  in.route = sc.route_ids;
  in.ego_route_s_m = reg.ego_route_s_m;
  in.ego_speed_mps = sc.ego.speed_mps;
  in.ego_accel_mps2 = sc.ego.accel_mps2;
  if (r != nullptr && r->static_pvs) {
    in.stop_route_s_m = r->static_pvs->stop_route_s_m;
  }
  return in;
}

/// A misregistered scenario: no assessment. Writes the diagnostic heatmap (raster and lanes, no
/// risk) and plan_input.yaml with the status, removes risk outputs of an earlier run in `out` so
/// none of them can be taken for this scenario's, prints the reason and exits 4.
[[noreturn]] void reportMisregistered(const Scenario& sc, risk::RiskMethod method,
                                      const risk::RegistrationCheck& reg, const fs::path& out,
                                      int pixels_per_cell) {
  risk::RiskResult r;
  r.method = method;
  r.ego_route_s_m = reg.ego_route_s_m;
  services::HeatmapOptions hopt;
  hopt.pixels_per_cell = pixels_per_cell;
  services::HeatmapOverlay overlay;
  overlay.title = "srq risk  " + fs::path(sc.file).filename().string() + "  |  MISREGISTERED: stop";
  const services::RgbImage img = services::renderHeatmap(
      sc.grid, FloatGrid::zeros(sc.grid.geometry), r, sc.map, sc.route, sc.ego, overlay, hopt);
  services::writePng(img, (out / "risk.png").string());
  for (const char* stale : {"route_risk.csv", "nodes.csv", "pvs.csv", "risk.tiff"}) {
    std::error_code ec;
    fs::remove(out / stale, ec);
  }
  services::writePlanInput(planInput(sc, method, reg, nullptr), (out / "plan_input.yaml").string());
  std::printf("scenario:     %s\n", sc.file.c_str());
  std::printf("status:       misregistered (not assessed; speed limit 0 m/s = stop)\n");
  std::printf("reason:       %s\n", reg.reason.c_str());
  std::printf(
      "              ego at route s %.2f m, d %.2f m; heading %.0f deg off the route; "
      "%.1f %% of %zu nearby lane samples observed\n",
      reg.ego_route_s_m, reg.ego_route_d_m, reg.heading_error_rad * 180.0 / std::numbers::pi,
      100.0 * reg.observed_lane_fraction, reg.lane_samples);
  std::printf("wrote:        %s/{risk.png, plan_input.yaml}\n", out.string().c_str());
  std::fflush(stdout);
  std::fprintf(
      stderr,
      "srq risk: %s: misregistered: the ego, route, lane map and visibility do not line up "
      "(%s)\n",
      sc.file.c_str(), reg.reason.c_str());
  throw ExitStatus{4};
}

/// Stage timings of one srq risk run [ms]: the risk stage (scene, then the SRQ stages, or a
/// baseline as one call: assess = their sum), then the outputs.
struct RiskTimes {
  double scene_ms = 0.0, nodes_ms = 0.0, zones_ms = 0.0, profile_ms = 0.0, assess_ms = 0.0;
  double paint_ms = 0.0, render_ms = 0.0, write_ms = 0.0;
};

/// The risk stage, timed per stage (SRQ) or as one call (baselines).
risk::RiskResult assessScenario(const Scenario& sc, risk::RiskMethod method, RiskTimes& times) {
  auto t0 = Clock::now();
  // From clouds: the vehicle raster for the vehicle stages, the pedestrian one for the zones.
  const bool two_rasters = !sc.grid_vehicle.cells.empty();
  const risk::RiskScene scene(sc.map, sc.route, two_rasters ? sc.grid_vehicle : sc.grid, sc.ego,
                              sc.risk, two_rasters ? &sc.grid : nullptr);
  times.scene_ms = msSince(t0);
  risk::RiskResult r;
  if (method != risk::RiskMethod::kSrq) {
    t0 = Clock::now();
    r = risk::assessRisk(scene, method);
    times.assess_ms = msSince(t0);
    return r;
  }
  t0 = Clock::now();
  r.method = risk::RiskMethod::kSrq;
  r.ego_route_s_m = scene.egoRouteS_m();
  r.ego_reach_m = scene.egoReach_m();
  r.filter_distance_m = scene.filterDistance_m();
  r.nodes = risk::findNodes(scene, &r.excluded_node_count);
  times.nodes_ms = msSince(t0);
  t0 = Clock::now();
  risk::PhantomZones z = risk::inferPhantomZones(scene, r.nodes);
  r.dynamic_pvs = std::move(z.dynamic_pvs);
  r.filtered_pvs_count = z.filtered_pvs_count;
  r.static_pvs = z.static_pvs;
  r.ppz = std::move(z.ppz);
  times.zones_ms = msSince(t0);
  t0 = Clock::now();
  r.route_profile = risk::computeRouteProfile(r, sc.map, sc.route, sc.risk);
  times.profile_ms = msSince(t0);
  times.assess_ms = times.nodes_ms + times.zones_ms + times.profile_ms;
  return r;
}

/// risk.tiff, risk.png, the CSV files and plan_input.yaml of an assessed scenario.
void writeRiskOutputs(const Scenario& sc, risk::RiskMethod method,
                      const risk::RegistrationCheck& reg, const risk::RiskResult& r,
                      const fs::path& out, int pixels_per_cell, RiskTimes& times) {
  auto t0 = Clock::now();
  const FloatGrid risk_map = risk::paintRiskMap(r, sc.map, sc.route, sc.grid.geometry, sc.risk);
  times.paint_ms = msSince(t0);

  t0 = Clock::now();
  services::HeatmapOptions hopt;
  hopt.pixels_per_cell = pixels_per_cell;
  services::HeatmapOverlay overlay;
  overlay.title =
      formatted("srq risk  %s  |  %s  |  ego %.1f m/s at route s %.1f m",
                std::string(risk::toString(method)).c_str(),
                fs::path(sc.file).filename().string().c_str(), sc.ego.speed_mps, r.ego_route_s_m);
  const services::RgbImage img =
      services::renderHeatmap(sc.grid, risk_map, r, sc.map, sc.route, sc.ego, overlay, hopt);
  times.render_ms = msSince(t0);
  t0 = Clock::now();
  services::writePng(img, (out / "risk.png").string());
  services::writeFloatTiff(risk_map, (out / "risk.tiff").string());
  writeCsvFiles(out, r);
  services::writePlanInput(planInput(sc, method, reg, &r), (out / "plan_input.yaml").string());
  times.write_ms = msSince(t0);
}

void printSummary(const Scenario& sc, risk::RiskMethod method, const risk::RegistrationCheck& reg,
                  const risk::RiskResult& r, const RiskTimes& times, const fs::path& out) {
  std::size_t n_static = 0;
  std::size_t n_relevant = 0;
  for (const auto& n : r.nodes) {
    n_static += n.is_static ? 1 : 0;
    n_relevant += n.is_relevant ? 1 : 0;
  }
  std::size_t runs = 0;
  for (const auto& l : r.ppz.lines) {
    runs += l.runs.size();
  }
  double max_risk = 0.0;
  double max_s = 0.0;
  for (std::size_t k = 0; k < r.route_profile.size(); ++k) {
    if (r.route_profile.risk[k] > max_risk) {
      max_risk = r.route_profile.risk[k];
      max_s = r.route_profile.s_m[k];
    }
  }
  const GridGeometry& g = sc.grid.geometry;
  std::printf("scenario:     %s%s%s\n", sc.file.c_str(), sc.description.empty() ? "" : "  -- ",
              sc.description.c_str());
  std::printf(
      "status:       ok (registration: ego %.2f m beside the route, heading %.0f deg "
      "off, %.0f %% of nearby lane samples observed)\n",
      std::abs(reg.ego_route_d_m), reg.heading_error_rad * 180.0 / std::numbers::pi,
      100.0 * reg.observed_lane_fraction);
  std::printf("lane map:     %s (%s), %zu lanes\n", sc.lane_map.file.c_str(),
              std::string(laneMapFormatName(sc.lane_map.format)).c_str(), sc.map.size());
  std::printf("route:        %zu lanes, %.1f m; ego at route s %.2f m, %.2f m/s\n",
              sc.route_ids.size(), sc.route.length_m(), r.ego_route_s_m, sc.ego.speed_mps);
  std::printf(
      "visibility:   %d x %d cells at %.2f m from %s%s: %zu visible, %zu occluded, %zu "
      "occupied\n",
      g.width, g.height, g.resolution_m, sc.visibility_source.c_str(),
      sc.clouds > 0 ? (" (" + std::to_string(sc.clouds) + " cloud(s))").c_str() : "",
      sc.grid.count(CellState::kVisible), sc.grid.count(CellState::kOccluded),
      sc.grid.count(CellState::kOccupied));
  std::printf("method:       %s (T_pred %.2f s, v_max %.2f m/s, pedestrians %s)\n",
              std::string(risk::toString(method)).c_str(), sc.risk.t_pred_s,
              sc.risk.vehicle_v_max_mps, sc.risk.pedestrians_enabled ? "on" : "off");
  std::printf("nodes:        %zu (%zu static, %zu relevant; %zu excluded near vehicles)\n",
              r.nodes.size(), n_static, n_relevant, r.excluded_node_count);
  std::printf("dynamic PVS:  %zu kept, %zu filtered (filter distance %.1f m)\n",
              r.dynamic_pvs.size(), r.filtered_pvs_count, r.filter_distance_m);
  for (const auto& p : r.dynamic_pvs) {
    std::printf("  lane %lld: [%.2f, %.2f] m (%.2f m), conflict at route s %.2f m\n",
                static_cast<long long>(p.lane_id), p.s_start_m, p.s_end_m, p.length_m(),
                p.conflict_route_s_m);
  }
  if (r.static_pvs) {
    std::printf("static PVS:   lane %lld, stop at route s %.2f m\n",
                static_cast<long long>(r.static_pvs->lane_id), r.static_pvs->stop_route_s_m);
  } else {
    std::printf("static PVS:   none\n");
  }
  std::printf("PPZ:          %zu approach lines, %zu occluded runs\n", r.ppz.lines.size(), runs);
  std::printf("route risk:   max %.4g at route s %.1f m (%zu samples)\n", max_risk, max_s,
              r.route_profile.size());
  std::printf("timings [ms]: load map %.2f, visibility %.2f", sc.load_map_ms, sc.visibility_ms);
  if (sc.clouds > 0) {
    std::printf(" (preprocess %.2f, octomap %.2f, raster %.2f)", sc.mapping_times.preprocess_ms,
                sc.mapping_times.octomap_ms, sc.mapping_times.raster_ms);
  }
  std::printf("\n              risk scene %.3f", times.scene_ms);
  if (method == risk::RiskMethod::kSrq) {
    std::printf(", nodes %.3f, zones %.3f, SRQ + route profile %.3f", times.nodes_ms,
                times.zones_ms, times.profile_ms);
  }
  std::printf(", risk stage total %.3f\n              paint %.3f, render %.2f, write %.2f\n",
              times.scene_ms + times.assess_ms, times.paint_ms, times.render_ms, times.write_ms);
  std::printf(
      "wrote:        %s/{risk.tiff, risk.png, route_risk.csv, plan_input.yaml, nodes.csv, "
      "pvs.csv}\n",
      out.string().c_str());
}

void runRisk(const RiskArgs& a) {
  const auto method = risk::parseRiskMethod(a.method);
  if (!method) {
    throw InvalidArgument("--method: '" + a.method + "' is not one of srq, particles, set-based");
  }
  Scenario sc = loadScenario(a.scenario);
  const fs::path out(a.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    throw IoError(a.out + ": cannot create directory (" + ec.message() + ")");
  }

  // Registration first (risk/registration.hpp): a scene that does not line up is not assessed.
  const services::SrqConfig cfg = sc.config.forMethod(*method);
  const risk::RegistrationCheck reg =
      risk::checkRegistration(sc.map, sc.route, sc.grid, sc.ego, cfg.registration);
  if (!reg.ok()) {
    reportMisregistered(sc, *method, reg, out, a.pixels_per_cell);
  }
  RiskTimes times;
  const risk::RiskResult r = assessScenario(sc, *method, times);
  writeRiskOutputs(sc, *method, reg, r, out, a.pixels_per_cell, times);
  printSummary(sc, *method, reg, r, times, out);
}

void addRiskCommand(CLI::App& app) {
  auto args = std::make_shared<RiskArgs>();
  CLI::App* cmd = app.add_subcommand(
      "risk",
      "Assess occlusion risk for one scenario (lane map, route, ego, clouds or a visibility PGM) "
      "and write risk.tiff, risk.png, route_risk.csv, nodes.csv and pvs.csv");
  cmd->add_option("--scenario", args->scenario, "scenario YAML (schema: README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output directory (created)")->required();
  cmd->add_option("--method", args->method, "srq | particles | set-based")->capture_default_str();
  cmd->add_option("--pixels-per-cell", args->pixels_per_cell, "heatmap upscaling [px/cell]")
      ->capture_default_str();
  cmd->callback([args] { runRisk(*args); });
}

const CommandRegistrar kRegistrar{30, "risk", &addRiskCommand};

}  // namespace
}  // namespace srq::cli
