#pragma once
// Parameters of the closed-loop simulator. Defaults are the frozen values of
// eval/config/eval.yaml (which documents why each was chosen), except ReactiveOptions::delay_s:
// 0.3 s here, 0.5 s in eval.yaml (eval/README.md "Frozen parameters").

#include <optional>
#include <string>

#include "srq/base/errors.hpp"

namespace srq::eval {

/// Time stepping.
struct SimOptions : Validatable<SimOptions> {
  double step_s = 0.02;               ///< [s] physics step (ego, agents, collision checks)
  double replan_period_s = 0.1;       ///< [s] sensing + risk + planning period (10 Hz)
  double min_timing_speed_mps = 1.0;  ///< [m/s] ego speed floor when timing an agent's release

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Ego actuation limits. The planner has its own (tighter) comfort limits; these bound what the
/// vehicle can do at all.
struct EgoLimits : Validatable<EgoLimits> {
  double max_accel_mps2 = 2.5;        ///< [m/s^2] largest forward acceleration
  double emergency_decel_mps2 = 8.0;  ///< [m/s^2] full braking on dry asphalt (~0.8 g)
  double tracking_jerk_mps3 = 6.0;    ///< [m/s^3] jerk bound while following the plan
  double emergency_jerk_mps3 = 30.0;  ///< [m/s^3] brake build-up rate in a reactive stop
  double speed_gain_per_s = 1.0;      ///< [1/s] feedback on plan speed error

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Reactive layer shared by every method: brake for a visible, conflicting real agent.
struct ReactiveOptions : Validatable<ReactiveOptions> {
  double delay_s = 0.3;        ///< [s] perception + actuation delay after first detection
  double time_margin_s = 1.0;  ///< [s] ego must clear the conflict this long before the agent
  double stop_margin_m = 1.0;  ///< [m] stop this far before the conflict zone

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

enum class SensingMode { kFast, kLidar };

/// Simulated lidar (rays against the world's shapes and the ground).
struct LidarOptions : Validatable<LidarOptions> {
  int channels = 32;                 ///< [-] vertical beams
  double min_elevation_deg = -25.0;  ///< [deg] lowest beam
  double max_elevation_deg = 10.0;   ///< [deg] highest beam
  double azimuth_step_deg = 0.4;     ///< [deg] horizontal resolution
  double max_range_m = 60.0;         ///< [m] returns beyond are dropped
  int min_hits_to_detect = 2;        ///< [-] returns on an agent needed to detect it

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

struct SensingOptions : Validatable<SensingOptions> {
  SensingMode mode = SensingMode::kFast;
  double grid_size_m = 100.0;       ///< [m] side of the square raster centred on the ego
  double resolution_m = 0.4;        ///< [m/cell] raster resolution (both modes)
  double range_m = 50.0;            ///< [m] sensor range for visibility and detection
  double min_block_height_m = 0.5;  ///< [m] shapes lower than this do not occlude (fast mode)
  LidarOptions lidar;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

struct EvalOptions : Validatable<EvalOptions> {
  SimOptions sim;
  EgoLimits ego;
  ReactiveOptions reactive;
  SensingOptions sensing;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

}  // namespace srq::eval
