#include "srq/services/plan_input.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "srq/base/errors.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::services {
void writePlanInput(const PlanInput& in, const std::string& path) {
  std::ofstream f(path);
  if (!f) {
    throw IoError(path + ": cannot write");
  }
  f << std::setprecision(12);
  f << "# srq risk -> srq plan: the plan's start, stop point, route and config (srq plan reads it\n"
       "# from beside route_risk.csv). Written by srq risk; paths are absolute.\n";
  f << "version: 1\n";
  f << "status: " << in.status << "\n";
  f << "reason: " << config::yamlQuoted(in.reason) << "\n";
  f << "method: " << in.method << "\n";
  f << "config: " << config::yamlQuoted(in.config) << "\n";
  f << "lane_map: " << laneMapSectionYaml(in.lane_map) << "\n";
  f << "route: [";
  for (std::size_t k = 0; k < in.route.size(); ++k) {
    f << (k > 0 ? ", " : "") << in.route[k];
  }
  f << "]\n";
  f << "ego: {route_s_m: " << in.ego_route_s_m << ", speed_mps: " << in.ego_speed_mps
    << ", accel_mps2: " << in.ego_accel_mps2 << "}   # [m], [m/s], [m/s^2]\n";
  if (in.stop_route_s_m) {
    f << "stop_route_s_m: " << *in.stop_route_s_m
      << "   # [m] static phantom vehicle's stop point\n";
  }
  if (!f) {
    throw IoError(path + ": write failed");
  }
}

PlanInput readPlanInput(const std::string& path) {
  config::Section root = config::Section::fromFile(path);
  PlanInput in;
  const int version = root.require<int>("version");
  if (version != 1) {
    root.fail("version", "must be 1, got " + std::to_string(version));
  }
  in.status = root.require<std::string>("status");
  if (in.status != "ok" && in.status != "misregistered") {
    root.fail("status", "'" + in.status + "' is not one of ok, misregistered");
  }
  SRQ_SECTION_GET(root, in, reason, method, config);
  {
    config::Section lm = root.child("lane_map");
    in.lane_map = readLaneMapSection(lm, std::filesystem::path(path).parent_path().string());
  }
  const auto ids = root.require<std::vector<long long>>("route");
  in.route.assign(ids.begin(), ids.end());
  {
    config::Section eg = root.child("ego");
    in.ego_route_s_m = eg.require<double>("route_s_m");
    eg.get("speed_mps", in.ego_speed_mps);
    eg.get("accel_mps2", in.ego_accel_mps2);
    eg.finish();
    if (!std::isfinite(in.ego_route_s_m) || !std::isfinite(in.ego_speed_mps) ||
        in.ego_speed_mps < 0.0 || !std::isfinite(in.ego_accel_mps2)) {
      eg.fail("route_s_m", "route_s_m, speed_mps (>= 0) and accel_mps2 must be finite");
    }
  }
  if (root.has("stop_route_s_m")) {
    in.stop_route_s_m = root.require<double>("stop_route_s_m");
  }
  root.finish();
  return in;
}

}  // namespace srq::services
