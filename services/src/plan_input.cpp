#include "srq/services/plan_input.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>

#include "srq/base/errors.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::services {
namespace {

/// A YAML double-quoted scalar.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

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
  f << "reason: " << quoted(in.reason) << "\n";
  f << "method: " << in.method << "\n";
  f << "config: " << quoted(in.config) << "\n";
  f << "lane_map: {path: " << quoted(in.lane_map_path) << ", format: " << in.lane_map_format;
  if (in.origin_lat_deg && in.origin_lon_deg) {
    f << ", origin_lat_deg: " << *in.origin_lat_deg << ", origin_lon_deg: " << *in.origin_lon_deg;
  }
  f << "}\nroute: [";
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
  root.get("reason", in.reason);
  root.get("method", in.method);
  root.get("config", in.config);
  {
    config::Section lm = root.child("lane_map");
    in.lane_map_path = lm.require<std::string>("path");
    lm.get("format", in.lane_map_format);
    if (lm.has("origin_lat_deg")) {
      in.origin_lat_deg = lm.require<double>("origin_lat_deg");
      in.origin_lon_deg = lm.require<double>("origin_lon_deg");
    }
    lm.finish();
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
