#include "srq/eval/options.hpp"

#include <cmath>

namespace srq::eval {
namespace {
bool check(bool ok, const char* what, std::string* why) {
  if (!ok && why != nullptr) {
    *why = what;
  }
  return ok;
}
bool pos(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

bool SimOptions::IsValid(std::string* why) const {
  return check(pos(step_s), "sim.step_s must be > 0", why) &&
         check(pos(replan_period_s) && replan_period_s >= step_s,
               "sim.replan_period_s must be >= step_s", why) &&
         check(pos(min_timing_speed_mps), "sim.min_timing_speed_mps must be > 0", why);
}

bool EgoLimits::IsValid(std::string* why) const {
  return check(pos(max_accel_mps2), "ego.max_accel_mps2 must be > 0", why) &&
         check(pos(emergency_decel_mps2), "ego.emergency_decel_mps2 must be > 0", why) &&
         check(pos(tracking_jerk_mps3), "ego.tracking_jerk_mps3 must be > 0", why) &&
         check(pos(emergency_jerk_mps3), "ego.emergency_jerk_mps3 must be > 0", why) &&
         check(std::isfinite(speed_gain_per_s) && speed_gain_per_s >= 0.0,
               "ego.speed_gain_per_s must be >= 0", why);
}

bool ReactiveOptions::IsValid(std::string* why) const {
  return check(std::isfinite(delay_s) && delay_s >= 0.0, "reactive.delay_s must be >= 0", why) &&
         check(std::isfinite(time_margin_s) && time_margin_s >= 0.0,
               "reactive.time_margin_s must be >= 0", why) &&
         check(std::isfinite(stop_margin_m) && stop_margin_m >= 0.0,
               "reactive.stop_margin_m must be >= 0", why);
}

bool LidarOptions::IsValid(std::string* why) const {
  return check(channels >= 1, "sensing.lidar.channels must be >= 1", why) &&
         check(min_elevation_deg < max_elevation_deg,
               "sensing.lidar.min_elevation_deg must be < max_elevation_deg", why) &&
         check(pos(azimuth_step_deg), "sensing.lidar.azimuth_step_deg must be > 0", why) &&
         check(pos(max_range_m), "sensing.lidar.max_range_m must be > 0", why) &&
         check(min_hits_to_detect >= 1, "sensing.lidar.min_hits_to_detect must be >= 1", why);
}

bool SensingOptions::IsValid(std::string* why) const {
  return check(pos(grid_size_m), "sensing.grid_size_m must be > 0", why) &&
         check(pos(resolution_m), "sensing.resolution_m must be > 0", why) &&
         check(pos(range_m), "sensing.range_m must be > 0", why) &&
         check(std::isfinite(min_block_height_m), "sensing.min_block_height_m must be finite",
               why) &&
         lidar.IsValid(why);
}

bool EvalOptions::IsValid(std::string* why) const {
  return sim.IsValid(why) && ego.IsValid(why) && reactive.IsValid(why) && sensing.IsValid(why);
}

}  // namespace srq::eval
