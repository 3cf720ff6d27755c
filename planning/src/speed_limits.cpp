// Speed limits from route risk, the stop point, curvature and the road (paper IV-E).
#include "srq/planning/speed_limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "srq/base/errors.hpp"

namespace srq::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool finitePositive(double x) { return std::isfinite(x) && x > 0.0; }
bool finiteNonNegative(double x) { return std::isfinite(x) && x >= 0.0; }

void validateRisk(const std::vector<double>& risk_s_m, const std::vector<double>& risk) {
  if (risk_s_m.size() != risk.size()) {
    std::ostringstream msg;
    msg << "route risk: " << risk_s_m.size() << " positions but " << risk.size() << " risk values";
    throw InvalidArgument(msg.str());
  }
  for (std::size_t i = 0; i < risk.size(); ++i) {
    if (!std::isfinite(risk_s_m[i]) || !std::isfinite(risk[i]) || risk[i] < 0.0) {
      std::ostringstream msg;
      msg << "route risk sample " << i << ": s_m = " << risk_s_m[i] << ", risk = " << risk[i]
          << " (need finite s and finite risk >= 0)";
      throw InvalidArgument(msg.str());
    }
    if (i > 0 && risk_s_m[i] < risk_s_m[i - 1]) {
      std::ostringstream msg;
      msg << "route risk sample " << i << ": s_m = " << risk_s_m[i]
          << " is smaller than the previous " << risk_s_m[i - 1] << " (need non-decreasing s)";
      throw InvalidArgument(msg.str());
    }
  }
}

void requireValid(const SpeedLimitOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("speed limit options: " + why);
  }
}

}  // namespace

const char* toString(RiskClass c) { return c == RiskClass::kVehicle ? "vehicle" : "pedestrian"; }

const char* toString(LimitPlacement p) { return p == LimitPlacement::kCluster ? "cluster" : "p_c"; }

std::optional<LimitPlacement> parseLimitPlacement(const std::string& name) {
  if (name == "cluster") {
    return LimitPlacement::kCluster;
  }
  if (name == "p_c") {
    return LimitPlacement::kAtPc;
  }
  return std::nullopt;
}

std::optional<FieldError> OcclusionLaw::Validate() const {
  if (!finiteNonNegative(c_th_min)) {
    return FieldError{"c_th_min", "must be >= 0"};
  }
  if (!std::isfinite(c_th_max) || c_th_max <= c_th_min) {
    return FieldError{"c_th_max", "must be finite and > c_th_min"};
  }
  if (!finiteNonNegative(v_occ_min_mps)) {
    return FieldError{"v_occ_min_mps", "must be >= 0"};
  }
  if (!std::isfinite(v_occ_max_mps) || v_occ_max_mps < v_occ_min_mps) {
    return FieldError{"v_occ_max_mps", "must be finite and >= v_occ_min_mps"};
  }
  return std::nullopt;
}

std::optional<FieldError> SpeedLimitOptions::Validate() const {
  if (!finitePositive(cluster_gap_m)) {
    return FieldError{"cluster_gap_m", "must be > 0"};
  }
  if (!finiteNonNegative(min_point_risk)) {
    return FieldError{"min_point_risk", "must be >= 0"};
  }
  for (const RiskClass c : {RiskClass::kVehicle, RiskClass::kPedestrian}) {
    if (auto e = nestedError(toString(c), law(c).Validate())) {
      return e;
    }
  }
  if (!finiteNonNegative(cluster_lead_time_s)) {
    return FieldError{"cluster_lead_time_s", "must be >= 0"};
  }
  if (!finiteNonNegative(cluster_lead_min_m)) {
    return FieldError{"cluster_lead_min_m", "must be >= 0"};
  }
  if (!finitePositive(stop_decel_mps2)) {
    return FieldError{"stop_decel_mps2", "must be > 0"};
  }
  if (!finiteNonNegative(stop_margin_m)) {
    return FieldError{"stop_margin_m", "must be >= 0"};
  }
  if (!finitePositive(a_lat_max_mps2)) {
    return FieldError{"a_lat_max_mps2", "must be > 0"};
  }
  if (!finiteNonNegative(default_road_limit_mps)) {
    return FieldError{"default_road_limit_mps", "must be >= 0"};
  }
  if (!finitePositive(sample_step_m)) {
    return FieldError{"sample_step_m", "must be > 0"};
  }
  if (!finiteNonNegative(extend_beyond_m)) {
    return FieldError{"extend_beyond_m", "must be >= 0"};
  }
  return std::nullopt;
}

bool RiskCluster::hasLimit() const { return std::isfinite(v_limit_mps); }

double occlusionSpeedLimit(double total_risk, const OcclusionLaw& law) {
  // Paper IV-E, eq. speed limit: linear from (c_th_min, v_occ_max) to (c_th_max, v_occ_min).
  if (total_risk < law.c_th_min) {
    return kInf;
  }
  if (total_risk > law.c_th_max) {
    return law.v_occ_min_mps;
  }
  const double slope = (law.v_occ_min_mps - law.v_occ_max_mps) / (law.c_th_max - law.c_th_min);
  return slope * (total_risk - law.c_th_min) + law.v_occ_max_mps;
}

std::vector<double> sampleLengths(const std::vector<double>& s_m, double fallback_m) {
  const std::size_t n = s_m.size();
  std::vector<double> ds(n, fallback_m);
  if (n < 2) {
    return ds;
  }
  ds.front() = s_m[1] - s_m[0];
  ds.back() = s_m[n - 1] - s_m[n - 2];
  for (std::size_t k = 1; k + 1 < n; ++k) {
    ds[k] = 0.5 * (s_m[k + 1] - s_m[k - 1]);
  }
  return ds;
}

double stopPointLimit(double s_m, double stop_s_m, double decel_mps2, double margin_m) {
  const double d = stop_s_m - margin_m - s_m;
  return d > 0.0 ? std::sqrt(2.0 * decel_mps2 * d) : 0.0;
}

std::vector<RiskCluster> clusterRisk(const std::vector<double>& risk_s_m,
                                     const std::vector<double>& risk,
                                     const SpeedLimitOptions& options, RiskClass risk_class) {
  requireValid(options);
  validateRisk(risk_s_m, risk);
  const OcclusionLaw& law = options.law(risk_class);
  // r_c = sum r_k ds_k: the cluster's integral of the risk density, so r_c and the thresholds
  // do not change with the sampling step (docs/risk_units.md).
  const std::vector<double> ds = sampleLengths(risk_s_m, options.sample_step_m);
  std::vector<RiskCluster> clusters;
  double weighted_sum = 0.0;
  double last_s = 0.0;
  bool open = false;
  auto close = [&]() {
    RiskCluster& c = clusters.back();
    c.weighted_s_m = weighted_sum / c.total_risk;  // paper eq. weighted average
    c.v_limit_mps = occlusionSpeedLimit(c.total_risk, law);
    if (c.hasLimit()) {
      // The limit must already hold at p_c: it starts lead_time * v_c + lead_min before p_c.
      // Over the cluster it also starts at the cluster's first point if that is earlier and
      // lasts to the last point; at p_c (the paper) it ends at p_c.
      const double lead_m =
          options.cluster_lead_time_s * c.v_limit_mps + options.cluster_lead_min_m;
      if (options.placement == LimitPlacement::kAtPc) {
        c.apply_begin_m = c.weighted_s_m - lead_m;
        c.apply_end_m = c.weighted_s_m;
      } else {
        c.apply_begin_m = std::min(c.s_begin_m, c.weighted_s_m - lead_m);
        c.apply_end_m = c.s_end_m;
      }
    } else {
      c.apply_begin_m = c.s_begin_m;
      c.apply_end_m = c.s_end_m;
    }
  };
  for (std::size_t i = 0; i < risk.size(); ++i) {
    if (!(risk[i] > options.min_point_risk)) {
      continue;
    }
    const double s = risk_s_m[i];
    if (!open || s - last_s > options.cluster_gap_m) {
      if (open) {
        close();
      }
      clusters.push_back(RiskCluster{});
      clusters.back().risk_class = risk_class;
      clusters.back().s_begin_m = s;
      weighted_sum = 0.0;
      open = true;
    }
    RiskCluster& c = clusters.back();
    c.s_end_m = s;
    c.total_risk += risk[i] * ds[i];
    weighted_sum += risk[i] * ds[i] * s;
    ++c.num_points;
    last_s = s;
  }
  if (open) {
    close();
  }
  return clusters;
}

SpeedLimitProfile computeSpeedLimits(const std::vector<double>& risk_s_m,
                                     const std::vector<double>& risk,
                                     std::optional<double> stop_s_m, const Route* route,
                                     const SpeedLimitOptions& options) {
  return computeSpeedLimits(risk_s_m, risk, {}, stop_s_m, route, options);
}

SpeedLimitProfile computeSpeedLimits(const std::vector<double>& risk_s_m,
                                     const std::vector<double>& vehicle_risk,
                                     const std::vector<double>& pedestrian_risk,
                                     std::optional<double> stop_s_m, const Route* route,
                                     const SpeedLimitOptions& options) {
  requireValid(options);
  if (stop_s_m && !std::isfinite(*stop_s_m)) {
    throw InvalidArgument("stop point: s_m is not finite");
  }
  if (!pedestrian_risk.empty() && pedestrian_risk.size() != risk_s_m.size()) {
    std::ostringstream msg;
    msg << "route risk: " << risk_s_m.size() << " positions but " << pedestrian_risk.size()
        << " pedestrian risk values";
    throw InvalidArgument(msg.str());
  }
  SpeedLimitProfile profile;
  // The classes are clustered apart and never added (docs/risk_units.md); minOver() takes the
  // minimum over all clusters.
  profile.clusters = clusterRisk(risk_s_m, vehicle_risk, options, RiskClass::kVehicle);
  if (!pedestrian_risk.empty()) {
    auto ped = clusterRisk(risk_s_m, pedestrian_risk, options, RiskClass::kPedestrian);
    profile.clusters.insert(profile.clusters.end(), ped.begin(), ped.end());
  }
  profile.stop_s_m = stop_s_m;
  profile.stop_decel_mps2 = options.stop_decel_mps2;
  profile.stop_margin_m = options.stop_margin_m;

  double length_m = 0.0;
  if (route != nullptr && !route->path().empty()) {
    length_m = route->length_m();
  } else {
    double last = 0.0;
    if (!risk_s_m.empty()) {
      last = std::max(last, risk_s_m.back());
    }
    if (stop_s_m) {
      last = std::max(last, *stop_s_m);
    }
    length_m = last + options.extend_beyond_m;
  }
  const auto n = static_cast<std::size_t>(std::ceil(length_m / options.sample_step_m - 1e-9)) + 1;
  profile.s_m.resize(n);
  profile.base_limit_mps.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = std::min(static_cast<double>(i) * options.sample_step_m, length_m);
    profile.s_m[i] = s;
    double v = options.default_road_limit_mps;
    if (route != nullptr && !route->path().empty()) {
      v = route->speedLimitAt(s);
      // Paper IV-E "Planning": curvature limit sqrt(a_lat_max / kappa).
      const double kappa = std::abs(route->path().curvatureAt(s));
      if (kappa > 0.0) {
        v = std::min(v, std::sqrt(options.a_lat_max_mps2 / kappa));
      }
    }
    profile.base_limit_mps[i] = v;
  }
  profile.v_limit_mps.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    profile.v_limit_mps[i] = profile.vLimitAt(profile.s_m[i]);
  }
  return profile;
}

SpeedLimitProfile stopLimits(double s_begin_m, double s_end_m, const SpeedLimitOptions& options) {
  if (!std::isfinite(s_begin_m) || !std::isfinite(s_end_m) || s_end_m < s_begin_m) {
    throw InvalidArgument("stopLimits: bounds must be finite with s_end_m >= s_begin_m");
  }
  SpeedLimitProfile p;
  p.s_m = {s_begin_m, std::max(s_end_m, s_begin_m + options.sample_step_m)};
  p.v_limit_mps = {0.0, 0.0};
  p.base_limit_mps = {0.0, 0.0};
  p.stop_decel_mps2 = options.stop_decel_mps2;
  p.stop_margin_m = options.stop_margin_m;
  return p;
}

namespace {

/// Index i with s_m[i] <= s < s_m[i + 1] (clamped to [0, n - 2]); n >= 2.
std::size_t sampleIndex(const std::vector<double>& s_m, double s) {
  const auto it = std::upper_bound(s_m.begin(), s_m.end(), s);
  const std::size_t i = it == s_m.begin() ? 0 : static_cast<std::size_t>(it - s_m.begin()) - 1;
  return std::min(i, s_m.size() - 2);
}

double baseAt(const SpeedLimitProfile& p, double s) {
  const std::size_t n = p.s_m.size();
  if (n == 0) {
    return kInf;
  }
  if (n == 1 || s <= p.s_m.front()) {
    return p.base_limit_mps.front();
  }
  if (s >= p.s_m.back()) {
    return p.base_limit_mps.back();
  }
  const std::size_t i = sampleIndex(p.s_m, s);
  if (s == p.s_m[i]) {
    return p.base_limit_mps[i];
  }
  return std::min(p.base_limit_mps[i], p.base_limit_mps[i + 1]);
}

double baseMinOver(const SpeedLimitProfile& p, double s0, double s1) {
  const std::size_t n = p.s_m.size();
  if (n == 0) {
    return kInf;
  }
  double v = std::min(baseAt(p, s0), baseAt(p, s1));
  if (n >= 2 && s1 > p.s_m.front() && s0 < p.s_m.back()) {
    const auto first = std::upper_bound(p.s_m.begin(), p.s_m.end(), s0);
    const auto last = std::upper_bound(p.s_m.begin(), p.s_m.end(), s1);
    for (auto it = first; it != last; ++it) {
      v = std::min(v, p.base_limit_mps[static_cast<std::size_t>(it - p.s_m.begin())]);
    }
  }
  return v;
}

}  // namespace

double SpeedLimitProfile::vLimitAt(double s) const { return minOver(s, s); }

double SpeedLimitProfile::minOver(double s0, double s1) const {
  if (s1 < s0) {
    std::swap(s0, s1);
  }
  double v = baseMinOver(*this, s0, s1);
  for (const RiskCluster& c : clusters) {
    if (c.hasLimit() && s0 <= c.apply_end_m && s1 >= c.apply_begin_m) {
      v = std::min(v, c.v_limit_mps);
    }
  }
  if (stop_s_m) {
    // Decreasing in s, so its minimum over [s0, s1] is at s1.
    v = std::min(v, stopPointLimit(s1, *stop_s_m, stop_decel_mps2, stop_margin_m));
  }
  return v;
}

}  // namespace srq::planning
