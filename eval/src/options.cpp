#include "srq/eval/options.hpp"

#include <cmath>

namespace srq::eval {
namespace {
/// The first failed check of a Validate(), in order.
struct Checks {
  std::optional<FieldError> error;
  Checks& check(bool ok, const char* field, const char* message) {
    if (!ok && !error) {
      error = FieldError{field, message};
    }
    return *this;
  }
};
bool pos(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

std::optional<FieldError> SimOptions::Validate() const {
  return Checks{}
      .check(pos(step_s), "sim.step_s", "must be > 0")
      .check(pos(replan_period_s) && replan_period_s >= step_s, "sim.replan_period_s",
             "must be >= step_s")
      .check(pos(min_timing_speed_mps), "sim.min_timing_speed_mps", "must be > 0")
      .error;
}

std::optional<FieldError> EgoLimits::Validate() const {
  return Checks{}
      .check(pos(max_accel_mps2), "ego.max_accel_mps2", "must be > 0")
      .check(pos(emergency_decel_mps2), "ego.emergency_decel_mps2", "must be > 0")
      .check(pos(tracking_jerk_mps3), "ego.tracking_jerk_mps3", "must be > 0")
      .check(pos(emergency_jerk_mps3), "ego.emergency_jerk_mps3", "must be > 0")
      .check(std::isfinite(speed_gain_per_s) && speed_gain_per_s >= 0.0, "ego.speed_gain_per_s",
             "must be >= 0")
      .error;
}

std::optional<FieldError> ReactiveOptions::Validate() const {
  return Checks{}
      .check(std::isfinite(delay_s) && delay_s >= 0.0, "reactive.delay_s", "must be >= 0")
      .check(std::isfinite(time_margin_s) && time_margin_s >= 0.0, "reactive.time_margin_s",
             "must be >= 0")
      .check(std::isfinite(stop_margin_m) && stop_margin_m >= 0.0, "reactive.stop_margin_m",
             "must be >= 0")
      .error;
}

std::optional<FieldError> LidarOptions::Validate() const {
  return Checks{}
      .check(channels >= 1, "sensing.lidar.channels", "must be >= 1")
      .check(min_elevation_deg < max_elevation_deg, "sensing.lidar.min_elevation_deg",
             "must be < max_elevation_deg")
      .check(pos(azimuth_step_deg), "sensing.lidar.azimuth_step_deg", "must be > 0")
      .check(pos(max_range_m), "sensing.lidar.max_range_m", "must be > 0")
      .check(min_hits_to_detect >= 1, "sensing.lidar.min_hits_to_detect", "must be >= 1")
      .error;
}

std::optional<FieldError> SensingOptions::Validate() const {
  auto e =
      Checks{}
          .check(pos(grid_size_m), "sensing.grid_size_m", "must be > 0")
          .check(pos(resolution_m), "sensing.resolution_m", "must be > 0")
          .check(pos(range_m), "sensing.range_m", "must be > 0")
          .check(std::isfinite(min_block_height_m), "sensing.min_block_height_m", "must be finite")
          .error;
  return e ? e : lidar.Validate();  // the lidar's fields carry their whole path (sensing.lidar.*)
}

std::optional<FieldError> EvalOptions::Validate() const {
  for (auto e : {sim.Validate(), ego.Validate(), reactive.Validate(), sensing.Validate()}) {
    if (e) {
      return e;
    }
  }
  return std::nullopt;
}

}  // namespace srq::eval
