#pragma once
// A closed-loop evaluation scenario: lanes, ego route, static occluders, scripted traffic and the
// occluded agents that come out of occlusion (paper V, Fig. 7). Format: eval/README.md.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "srq/eval/shapes.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/route.hpp"

namespace srq::config {
class Section;
}

namespace srq::eval {

enum class AgentType { kVehicle, kPedestrian };

/// A static occluder: building block, wall, parked car.
struct Occluder {
  std::string name;
  ConvexPrism prism;
};

/// Visible traffic driven by script (the truck of scenario 4): constant speed along a path.
struct ScriptedVehicle {
  std::string name;
  Polyline path;
  double start_u_m = 0.0;  ///< [m] arc length along path at t = 0
  double speed_mps = 0.0;  ///< [m/s] constant speed (0 = stopped)
  double length_m = 4.5;   ///< [m]
  double width_m = 1.8;    ///< [m]
  double height_m = 1.5;   ///< [m]
};

/// An agent hidden at the start that is released when the ego passes trigger_ego_s_m and timed
/// to reach the conflict with the ego route when the ego would (paper V: speeds uniform in
/// [v_road, 1.5 v_road] for vehicles, [4, 6] km/h for pedestrians).
struct OccludedAgentSpec {
  std::string name;
  AgentType type = AgentType::kVehicle;
  Polyline path;                   ///< map frame, direction of travel
  double trigger_ego_s_m = 0.0;    ///< [m] ego route s that releases the agent
  double speed_min_mps = 0.0;      ///< [m/s] lower end of the uniform speed draw
  double speed_max_mps = 0.0;      ///< [m/s] upper end of the uniform speed draw
  double meet_offset_min_s = 0.0;  ///< [s] uniform offset added to the meeting time (< 0: earlier)
  double meet_offset_max_s = 0.0;  ///< [s]
  double length_m = 4.5;           ///< [m]
  double width_m = 1.8;            ///< [m]
  double height_m = 1.5;           ///< [m]
};

/// [m] the ego has stopped at a stop line when its front is at most this far before the line.
inline constexpr double kStopLineReachM = 1.0;

struct EgoSpec {
  std::vector<LaneId> route_lanes;
  double start_s_m = 0.0;         ///< [m] route s of the ego centre at t = 0
  double start_speed_mps = 0.0;   ///< [m/s]
  double goal_s_m = 0.0;          ///< [m] route s the ego centre must reach to be "through"
  double length_m = 4.8;          ///< [m] ego box
  double width_m = 1.9;           ///< [m]
  double sensor_height_m = 1.9;   ///< [m] lidar above ground
  double sensor_forward_m = 1.0;  ///< [m] lidar ahead of the box centre
  /// [m] route s of a stop line (a stop sign's): the ego's front must come to a stop at most
  /// kStopLineReachM before it, for stop_dwell_s, before it may go on. nullopt: none.
  std::optional<double> stop_line_s_m;
  double stop_dwell_s = 1.0;  ///< [s] how long the ego must stand at the stop line
};

struct Scenario {
  std::string name;            ///< short id used in tables and file names
  std::string description;     ///< one line for humans
  int paper_scenario = 0;      ///< 1..5: the paper's Fig. 7 / Table 1 row it models; 0 = none
  double time_limit_s = 40.0;  ///< [s] not through by then = timeout (counted apart from freezes)
  LaneMap lanes;
  Route route;
  EgoSpec ego;
  std::vector<Occluder> occluders;
  std::vector<ScriptedVehicle> vehicles;
  std::vector<OccludedAgentSpec> agents;
  std::string source;  ///< file it came from
};

/// Reads a scenario from a parsed YAML document (unknown keys rejected).
/// @throws ConfigError naming the key, ValidationError / RouteError for bad lanes or route.
Scenario parseScenario(config::Section& root);
/// Loads a scenario file. @throws ParseError, ConfigError, ValidationError, RouteError.
Scenario loadScenario(const std::string& file);
/// All *.yaml files of a directory, sorted by file name. @throws IoError if it is not a directory.
std::vector<std::string> listScenarioFiles(const std::string& dir);

}  // namespace srq::eval
