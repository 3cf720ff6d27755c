#include "srq/risk/risk_options.hpp"

#include <algorithm>
#include <cmath>

namespace srq::risk {

std::string_view toString(RiskMethod method) {
  switch (method) {
    case RiskMethod::kSrq:
      return "srq";
    case RiskMethod::kParticles:
      return "particles";
    case RiskMethod::kSetBased:
      return "set-based";
  }
  return "srq";
}

std::optional<RiskMethod> parseRiskMethod(std::string_view text) {
  if (text == "srq") {
    return RiskMethod::kSrq;
  }
  if (text == "particles") {
    return RiskMethod::kParticles;
  }
  if (text == "set-based") {
    return RiskMethod::kSetBased;
  }
  return std::nullopt;
}

double RiskOptions::filterDistance_m(double ego_speed_mps) const {
  return std::max(filter_min_distance_m, filter_time_s * std::max(0.0, ego_speed_mps));
}

std::optional<FieldError> RiskOptions::Validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!pos(t_pred_s)) {
    return FieldError{"t_pred_s", "must be > 0"};
  }
  if (!pos(vehicle_v_max_mps)) {
    return FieldError{"vehicle_v_max_mps", "must be > 0"};
  }
  if (!pos(pedestrian_v_max_mps)) {
    return FieldError{"pedestrian_v_max_mps", "must be > 0"};
  }
  if (!nonneg(pedestrian_footprint_m) || pedestrian_footprint_m > 2.0) {
    return FieldError{"pedestrian_footprint_m", "must be in [0, 2]"};
  }
  if (!pos(node_step_m) || node_step_m > 5.0) {
    return FieldError{"node_step_m", "must be in (0, 5]"};
  }
  if (!pos(search_radius_m)) {
    return FieldError{"search_radius_m", "must be > 0"};
  }
  if (!nonneg(node_clearance_m)) {
    return FieldError{"node_clearance_m", "must be >= 0"};
  }
  if (!nonneg(static_max_heading_deg) || static_max_heading_deg > 180.0) {
    return FieldError{"static_max_heading_deg", "must be in [0, 180]"};
  }
  if (!nonneg(static_min_hidden_length_m)) {
    return FieldError{"static_min_hidden_length_m", "must be >= 0"};
  }
  if (!nonneg(ego_max_accel_mps2)) {
    return FieldError{"ego_max_accel_mps2", "must be >= 0"};
  }
  if (!nonneg(corridor_margin_m)) {
    return FieldError{"corridor_margin_m", "must be >= 0"};
  }
  if (!(lateral_confidence > 0.0 && lateral_confidence < 1.0)) {
    return FieldError{"lateral_confidence", "must be in (0, 1)"};
  }
  if (!pos(lateral_cutoff_sigma)) {
    return FieldError{"lateral_cutoff_sigma", "must be > 0"};
  }
  if (!nonneg(filter_time_s)) {
    return FieldError{"filter_time_s", "must be >= 0"};
  }
  if (!nonneg(filter_min_distance_m)) {
    return FieldError{"filter_min_distance_m", "must be >= 0"};
  }
  if (!pos(route_step_m) || route_step_m > 5.0) {
    return FieldError{"route_step_m", "must be in (0, 5]"};
  }
  if (!pos(pedestrian_transect_spacing_m) || pedestrian_transect_spacing_m > 5.0) {
    return FieldError{"pedestrian_transect_spacing_m", "must be in (0, 5]"};
  }
  if (particle_count < 1 || particle_count > 10000000) {
    return FieldError{"particle_count", "must be in [1, 1e7]"};
  }
  return nestedError("memory", memory.Validate());
}

}  // namespace srq::risk
