#include "srq/services/config_dds.hpp"

#include <cmath>
#include <filesystem>

#include "srq/base/point_cloud.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/services/files.hpp"

namespace srq::services {
namespace fs = std::filesystem;

namespace {

Recording readInlineScene(config::Section& sec, const fs::path& base) {
  Recording rec;
  rec.manifest_file = sec.file();
  rec.name = "scene";
  {
    config::Section lm = sec.child("lane_map");
    rec.lane_map = readLaneMapSection(lm, base.string());
  }
  rec.route = sec.require<std::vector<LaneId>>("route");
  if (rec.route.empty()) {
    sec.fail("route", "must name at least one lane id");
  }
  {
    config::Section sensor = sec.child("sensor");
    rec.sensor_pose_ego = readSensorSection(sensor, base.string());
  }
  std::string frame = "sensor";
  sec.get("cloud_frame", frame);
  if (frame != "sensor" && frame != "ego") {
    sec.fail("cloud_frame", "must be sensor or ego, not '" + frame + "'");
  }
  rec.clouds_in_ego_frame = frame == "ego";
  {
    config::Section ego = sec.child("ego");
    readEgoFootprint(ego, rec);
  }
  return rec;
}

}  // namespace

std::optional<FieldError> DdsServiceOptions::Validate() const {
  // DDSI maps domain d to UDP port 7400 + 250 d; above 232 the ports overflow.
  if (domain_id && *domain_id > 232) {
    return FieldError{"domain_id", "must be in 0..232"};
  }
  if (!(std::isfinite(max_lag_s) && max_lag_s > 0.0)) {
    return FieldError{"max_lag_s", "must be a finite value > 0"};
  }
  if (!(std::isfinite(ego_match_s) && ego_match_s >= 0.0)) {
    return FieldError{"ego_match_s", "must be a finite value >= 0"};
  }
  if (!(std::isfinite(ego_wait_s) && ego_wait_s >= 0.0)) {
    return FieldError{"ego_wait_s", "must be a finite value >= 0"};
  }
  if (!(std::isfinite(status_period_s) && status_period_s > 0.0)) {
    return FieldError{"status_period_s", "must be a finite value > 0"};
  }
  if (history_depth < 1) {
    return FieldError{"history_depth", "must be >= 1"};
  }
  if (sensor_reliability != "best_effort" && sensor_reliability != "reliable") {
    return FieldError{"sensor_reliability",
                      "must be best_effort or reliable, not '" + sensor_reliability + "'"};
  }
  if (ego_input != "ego_state" && ego_input != "odometry") {
    return FieldError{"ego_input", "must be ego_state or odometry, not '" + ego_input + "'"};
  }
  if (odometry.topic.empty() || odometry.frame_id.empty() || odometry.child_frame_id.empty()) {
    return FieldError{"odometry", "topic, frame_id and child_frame_id must not be empty"};
  }
  if (!(std::isfinite(costmap_full_scale_risk) && costmap_full_scale_risk > 0.0)) {
    return FieldError{"costmap_full_scale_risk", "must be a finite value > 0"};
  }
  if (planner_input != "limits" && planner_input != "risk_map") {
    return FieldError{"planner_input", "must be limits or risk_map, not '" + planner_input + "'"};
  }
  if (!(std::isfinite(risk_map_corridor_half_width_m) && risk_map_corridor_half_width_m >= 0.0)) {
    return FieldError{"risk_map_corridor_half_width_m", "must be a finite value >= 0"};
  }
  if (!(std::isfinite(route_grid_margin_m) && route_grid_margin_m >= 0.0)) {
    return FieldError{"route_grid_margin_m", "must be a finite value >= 0"};
  }
  if (risk_map_topic.empty()) {
    return FieldError{"risk_map_topic", "must not be empty"};
  }
  return std::nullopt;
}

void readDdsServiceOptions(config::Section& sec, DdsServiceOptions& out) {
  if (sec.has("domain_id")) {
    const int id = sec.require<int>("domain_id");
    if (id < 0) {
      sec.fail("domain_id", "must be in 0..232");
    }
    out.domain_id = static_cast<std::uint32_t>(id);
  }
  SRQ_SECTION_GET(sec, out, partition, max_lag_s, ego_match_s, ego_wait_s, status_period_s,
                  publish_heatmap, publish_grid_map, history_depth, sensor_reliability, ego_input);
  if (sec.has("odometry")) {
    config::Section odom = sec.child("odometry");
    SRQ_SECTION_GET(odom, out.odometry, topic, frame_id, child_frame_id);
    odom.finish();
  }
  SRQ_SECTION_GET(sec, out, costmap_full_scale_risk, publish_speed_limits, planner_input,
                  risk_map_corridor_half_width_m, publish_route_grid, route_grid_margin_m,
                  risk_map_topic);
  sec.finishValid(out);
}

ServiceConfig loadServiceConfig(const std::string& path) {
  config::Section root = config::Section::fromFile(path);
  const fs::path base = fs::path(path).parent_path();
  ServiceConfig cfg;
  cfg.file = path;
  if (root.has("srq_config")) {
    const std::string srq_file = root.requireFile(base, "srq_config");
    cfg.srq = loadConfig(srq_file);
  }
  config::Section dds = root.child("dds");
  readDdsServiceOptions(dds, cfg.dds);
  if (root.has("scene")) {
    config::Section scene = root.child("scene");
    if (scene.has("recording")) {
      const std::string manifest = resolvePath(base, scene.require<std::string>("recording"));
      cfg.scene = loadRecording(manifest);
      if (cfg.scene->route_auto) {
        // The services need the route before the first frame: match the recording's drive now.
        (void)resolveAutoRoute(*cfg.scene, loadSceneLaneMap(cfg.scene->lane_map));
      }
      cfg.scene->frames.clear();  // only the scene is used; the frames belong to srq-replay
    } else {
      cfg.scene = readInlineScene(scene, base);
    }
    scene.finish();
  }
  root.finish();
  return cfg;
}

const Recording& ServiceConfig::requireScene(const std::string& for_what) const {
  if (!scene) {
    throw ConfigError(file + ": scene: is required " + for_what);
  }
  return *scene;
}

}  // namespace srq::services
