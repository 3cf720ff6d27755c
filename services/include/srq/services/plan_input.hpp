#pragma once
// What `srq risk` hands to `srq plan` beside route_risk.csv (plan_input.yaml): where the plan
// starts (the ego's route position and state), the static phantom vehicle's stop point, the route
// and its lane map (for the curvature and lane speed limits), the risk method and the config, so
// that `srq plan` plans as `srq process` does for the same frame.
//
//   version: 1
//   status: ok                      # ok | misregistered (then the plan is a stop)
//   reason: ""                      # why misregistered
//   method: srq                     # srq | particles | set-based (selects methods: thresholds)
//   config: /abs/srq.yaml           # base config of the scenario ("" = built-in defaults)
//   lane_map: {file: /abs/map.osm, format: lanelet2, origin: {lat: 49.0, lon: 8.4}}   # scene.hpp
//   route: [1, 2, 3]
//   ego: {route_s_m: 23.4, speed_mps: 5.0, accel_mps2: 0.0}
//   stop_route_s_m: 41.2            # absent without a static PVS

#include <optional>
#include <string>
#include <vector>

#include "srq/base/types.hpp"
#include "srq/services/scene.hpp"

namespace srq::services {

struct PlanInput {
  std::string status = "ok";  ///< "ok" or "misregistered"
  std::string reason;         ///< RegistrationCheck::reason when misregistered
  std::string method = "srq";
  std::string config;      ///< absolute path of the base srq config, "" for the built-in defaults
  LaneMapSource lane_map;  ///< written with an absolute path
  std::vector<LaneId> route;
  double ego_route_s_m = 0.0;            ///< [m]
  double ego_speed_mps = 0.0;            ///< [m/s]
  double ego_accel_mps2 = 0.0;           ///< [m/s^2]
  std::optional<double> stop_route_s_m;  ///< [m] the static phantom vehicle's stop point
};

/// Writes `in` as YAML. @throws IoError naming the file.
void writePlanInput(const PlanInput& in, const std::string& path);

/// Reads a plan_input.yaml. Unknown keys are errors.
/// @throws ParseError / ConfigError naming the file and key.
PlanInput readPlanInput(const std::string& path);

}  // namespace srq::services
