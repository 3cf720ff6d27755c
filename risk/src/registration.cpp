#include "srq/risk/registration.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"

namespace srq::risk {
namespace {

/// |a| wrapped to [0, pi].
double angleDistance(double a_rad) {
  const double w = std::remainder(a_rad, 2.0 * std::numbers::pi);
  return std::abs(w);
}

}  // namespace

std::optional<FieldError> RegistrationOptions::Validate() const {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!nonneg(lateral_tolerance_m)) {
    return FieldError{"lateral_tolerance_m", "must be finite and >= 0"};
  }
  if (!nonneg(max_heading_error_rad) || max_heading_error_rad > std::numbers::pi) {
    return FieldError{"max_heading_error_rad", "must be in [0, pi]"};
  }
  if (!nonneg(max_start_ahead_m)) {
    return FieldError{"max_start_ahead_m", "must be finite and >= 0"};
  }
  if (!nonneg(max_start_behind_m)) {
    return FieldError{"max_start_behind_m", "must be finite and >= 0"};
  }
  if (!nonneg(max_past_end_m)) {
    return FieldError{"max_past_end_m", "must be finite and >= 0"};
  }
  if (!(std::isfinite(overlap_radius_m) && overlap_radius_m > 0.0)) {
    return FieldError{"overlap_radius_m", "must be > 0"};
  }
  if (!(std::isfinite(overlap_step_m) && overlap_step_m > 0.0)) {
    return FieldError{"overlap_step_m", "must be > 0"};
  }
  if (!(min_observed_lane_fraction >= 0.0 && min_observed_lane_fraction <= 1.0)) {
    return FieldError{"min_observed_lane_fraction", "must be in [0, 1]"};
  }
  return std::nullopt;
}

std::string_view toString(RegistrationIssue issue) {
  switch (issue) {
    case RegistrationIssue::kNone:
      return "ok";
    case RegistrationIssue::kRouteStartsAhead:
      return "route_starts_ahead";
    case RegistrationIssue::kRouteFarBehind:
      return "route_far_behind";
    case RegistrationIssue::kPastRouteEnd:
      return "past_route_end";
    case RegistrationIssue::kOffRoute:
      return "off_route";
    case RegistrationIssue::kAgainstRoute:
      return "against_route";
    case RegistrationIssue::kNoLaneOverlap:
      return "no_lane_overlap";
  }
  return "?";
}

RegistrationCheck checkRegistration(const LaneMap& lanes, const Route& route,
                                    const VisibilityGrid& visibility, const EgoState& ego,
                                    const RegistrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("RegistrationOptions: " + why);
  }
  if (route.path().empty()) {
    throw InvalidArgument("checkRegistration: empty route");
  }
  RegistrationCheck c;
  const FrenetPoint f = route.projectEgo(ego.position_m);
  c.ego_route_s_m = f.s_m;
  c.ego_route_d_m = f.d_m;
  const double s_on = std::clamp(f.s_m, 0.0, route.length_m());
  c.half_width_m = 0.5 * route.widthAt(s_on);
  c.heading_error_rad = angleDistance(ego.yaw_rad - route.path().headingAt(s_on));

  auto fail = [&c](RegistrationIssue issue, std::string reason) {
    c.issue = issue;
    c.reason = std::string(toString(issue)) + ": " + std::move(reason);
    return c;
  };
  // Where along the route: projections beyond the ends extend the end segments, so s < 0 is
  // before the route's start and s > length past its end.
  if (f.s_m < -options.max_start_ahead_m) {
    return fail(RegistrationIssue::kRouteStartsAhead,
                formatted("the route starts %.1f m ahead of the ego (tolerance %.1f m)", -f.s_m,
                          options.max_start_ahead_m));
  }
  if (f.s_m > route.length_m() + options.max_past_end_m) {
    return fail(RegistrationIssue::kPastRouteEnd,
                formatted("the ego is %.1f m past the end of the %.1f m route (tolerance %.1f m)",
                          f.s_m - route.length_m(), route.length_m(), options.max_past_end_m));
  }
  if (f.s_m > options.max_start_behind_m) {
    return fail(RegistrationIssue::kRouteFarBehind,
                formatted("the route starts %.1f m behind the ego (tolerance %.1f m)", f.s_m,
                          options.max_start_behind_m));
  }
  if (std::abs(f.d_m) > c.half_width_m + options.lateral_tolerance_m) {
    return fail(RegistrationIssue::kOffRoute,
                formatted("the ego is %.1f m beside its route (half lane width %.2f m + tolerance "
                          "%.1f m)",
                          std::abs(f.d_m), c.half_width_m, options.lateral_tolerance_m));
  }
  if (c.heading_error_rad > options.max_heading_error_rad) {
    return fail(RegistrationIssue::kAgainstRoute,
                formatted("the ego heading is %.0f deg off its route's (tolerance %.0f deg)",
                          c.heading_error_rad * 180.0 / std::numbers::pi,
                          options.max_heading_error_rad * 180.0 / std::numbers::pi));
  }
  // Overlap of the raster with the lanes around the ego: cells outside the raster count as not
  // observed (VisibilityGrid::stateAt), so a raster centred elsewhere observes none of them.
  std::size_t observed = 0;
  const double r2 = options.overlap_radius_m * options.overlap_radius_m;
  for (const LaneId id : lanes.lanesNear(ego.position_m, options.overlap_radius_m)) {
    const Polyline& cl = lanes.at(id).centerline;
    const double len = cl.length_m();
    const auto steps = static_cast<std::size_t>(std::floor(len / options.overlap_step_m));
    for (std::size_t k = 0; k <= steps; ++k) {
      const Position2d p = cl.pointAt(static_cast<double>(k) * options.overlap_step_m);
      if ((p - ego.position_m).squaredNorm() > r2) {
        continue;
      }
      ++c.lane_samples;
      observed += visibility.stateAt(p) != CellState::kOccluded ? 1 : 0;
    }
  }
  c.observed_lane_fraction =
      c.lane_samples == 0 ? 0.0
                          : static_cast<double>(observed) / static_cast<double>(c.lane_samples);
  if (c.observed_lane_fraction < options.min_observed_lane_fraction) {
    return fail(
        RegistrationIssue::kNoLaneOverlap,
        formatted("only %.1f %% of the lane samples within %.0f m of the ego lie in observed "
                  "raster cells (minimum %.1f %%): the cloud does not cover the map's lanes",
                  100.0 * c.observed_lane_fraction, options.overlap_radius_m,
                  100.0 * options.min_observed_lane_fraction));
  }
  return c;
}

}  // namespace srq::risk
