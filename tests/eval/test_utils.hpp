#pragma once
// Shared scenes for the eval tests.

#include <string>

#include "srq/risk/lane_map.hpp"
#include "srq/risk/route.hpp"

namespace srq::eval::test {

/// Ego route along y = 0 from x = -50 to 50 (lane 1) and a crossing agent path along x = 0 from
/// y = -40 to 40.
struct StraightWorld {
  LaneMap map;
  Route route;
  Polyline agent_path;
};

inline StraightWorld crossingWorld() {
  StraightWorld w;
  Lane ego;
  ego.id = 1;
  ego.centerline = Polyline({{-50.0, 0.0}, {50.0, 0.0}});
  Lane cross;
  cross.id = 2;
  cross.centerline = Polyline({{0.0, -40.0}, {0.0, 40.0}});
  w.map = LaneMap({ego, cross});
  w.route = Route::build(w.map, {1});
  w.agent_path = cross.centerline;
  return w;
}

/// A minimal scenario file text (straight road, one crossing vehicle, one building).
inline std::string crossingScenarioYaml() {
  return R"(
name: crossing
paper_scenario: 3
time_limit_s: 30
ego:
  route: [1]
  start_s_m: 0
  start_speed_mps: 8
  goal_s_m: 90
lanes:
  - id: 1
    points: [[-50, -1.75], [50, -1.75]]
    speed_limit_kph: 30
  - id: 2
    points: [[1.75, -60], [1.75, 60]]
    speed_limit_kph: 36
occluders:
  - name: block
    polygon: [[-40, -40], [-5, -40], [-5, -5], [-40, -5]]
    height_m: 10
occluded_agents:
  - name: crosser
    type: vehicle
    lanes: [2]
    trigger_ego_s_m: 20
)";
}

}  // namespace srq::eval::test
