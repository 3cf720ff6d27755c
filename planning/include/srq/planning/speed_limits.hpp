#pragma once
// Speed limits along the route from occlusion risk, a static stop point, curvature and the road
// (paper IV-E "Speed Limit" and "Planning"). Pure functions over value types: no I/O, no clocks.

#include <optional>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/risk/route.hpp"

namespace srq::planning {

/// The class of phantom agent a route risk profile and its clusters belong to. Vehicle and
/// pedestrian risk have different units (docs/risk_units.md) and are never added: each class is
/// clustered on its own with its own thresholds, and the combined limit takes the minimum.
enum class RiskClass { kVehicle, kPedestrian };

/// "vehicle" / "pedestrian".
const char* toString(RiskClass c);

/// The speed-limit law of one risk class (paper IV-E eq. speed limit). c_th_* are in the unit of
/// the class's cluster risk r_c = sum_k r_k ds_k (docs/risk_units.md): SRQ vehicles [m^3/s],
/// SRQ pedestrians [m^4/s], set-based [m] (metres of route inside a reachable set).
///
/// The defaults are the phantom vehicle law, chosen on the closed-loop threshold sweep of
/// eval/README.md ("Threshold sweep"): the fastest point of its 24 without a collision in 50 runs
/// of each scenario. SpeedLimitOptions::pedestrian has its own, chosen later with the geodesic
/// pedestrian reach (eval/README.md "One pedestrian model for both sensing modes").
struct OcclusionLaw {
  /// [r_c] c_th_min: below this cluster risk there is no occlusion limit.
  double c_th_min = 50.0;
  /// [r_c] c_th_max: above this cluster risk the limit is v_occ_min (vehicle clusters near an
  /// occluded cross road reach 1e3-5e4 m^3/s, so the law grades over the lower part of them).
  double c_th_max = 1000.0;
  /// [m/s] v_occ_max: the limit at r_c = c_th_min (30 km/h, urban caution speed; tuning).
  double v_occ_max_mps = 8.33;
  /// [m/s] v_occ_min: the limit for r_c >= c_th_max; > 0 keeps the ego from freezing (paper IV-E;
  /// 7.2 km/h: the sweep's 1 m/s was slower and no safer).
  double v_occ_min_mps = 2.0;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
  /// Ceres-style: false and *why = "field message" if Validate() finds an error.
  bool IsValid(std::string* why) const { return reportValidity(Validate(), why); }
};

/// Where a cluster's limit v_c is in force along the route.
enum class LimitPlacement {
  /// From the lead-in before p_c (or the cluster's first point if earlier) to the cluster's last
  /// point: the ego holds v_c over the whole risky stretch.
  kCluster,
  /// At p_c as the paper (IV-E: "the speed limit and its position"): from the lead-in before p_c
  /// to p_c, so the ego is at v_c when it reaches p_c and may speed up after it.
  kAtPc,
};

/// "cluster" / "p_c".
const char* toString(LimitPlacement p);
/// Inverse of toString(LimitPlacement); nullopt for anything else.
std::optional<LimitPlacement> parseLimitPlacement(const std::string& name);

/// Parameters of computeSpeedLimits(). The paper fixes none of the numbers; each default says
/// where it comes from. The cluster risk is r_c = sum_k r_k ds_k (the paper's sum of point
/// risks times the route length each point stands for), so thresholds do not depend on the
/// route sampling step (a former per-sample threshold times 0.5 m gives the same limits at the
/// default route_step_m). Scale (SRQ vehicle): a phantom lane crossing the route gives r_c of
/// roughly 50 [m^3/s] for a 5 m occluded stretch and 5000 for a 30 m one at v_max 12.5 m/s,
/// T_pred 3 s (docs/risk_units.md).
struct SpeedLimitOptions : Validatable<SpeedLimitOptions> {
  /// [m] two risk points farther apart than this along s belong to different clusters (paper
  /// IV-E: "these points should be clustered"; 2 m = 4 route samples of 0.5 m, tuning value).
  double cluster_gap_m = 2.0;
  /// [risk] a route point "has occlusion risk" when its risk exceeds this (filters float noise).
  double min_point_risk = 1e-9;
  /// The law for phantom vehicle clusters (`vehicle:` in YAML).
  OcclusionLaw vehicle;
  /// The law for phantom pedestrian clusters (`pedestrian:` in YAML): c_th 1 / 20 m^4/s (with
  /// the geodesic pedestrian reach a cluster at a gap between parked cars is ~5-8), 8.33 / 2 m/s.
  OcclusionLaw pedestrian{1.0, 20.0, 8.33, 2.0};
  /// Where a cluster's limit holds (`placement: cluster | p_c`). Default kCluster: with p_c the
  /// ego speeds up after the risk-weighted centre while the rest of the occluded stretch (up to
  /// half of a long cluster) is still ahead; see docs/risk_units.md for the measured difference.
  LimitPlacement placement = LimitPlacement::kCluster;

  /// The law of one class.
  const OcclusionLaw& law(RiskClass c) const {
    return c == RiskClass::kVehicle ? vehicle : pedestrian;
  }
  /// [s] lead time of a cluster limit: it is in force from lead_time_s * v_c + lead_min_m before
  /// p_c (or from the cluster's first point if that is earlier), so the ego is already at or
  /// under v_c when it reaches p_c and at least lead_time_s / dt knots of the plan see it first.
  double cluster_lead_time_s = 1.0;
  /// [m] constant part of the lead distance before p_c (see cluster_lead_time_s).
  double cluster_lead_min_m = 2.0;
  /// [m/s^2] comfortable deceleration for the static phantom vehicle's stop point: the limit is
  /// sqrt(2 a (s_stop - stop_margin_m - s)), so the ego can always stop before it (typical
  /// comfortable braking 2 m/s^2; tuning).
  double stop_decel_mps2 = 2.0;
  /// [m] standoff between the ego's route position and the stop point (ego front overhang plus a
  /// buffer; tuning). The limit is 0 from s_stop - stop_margin_m on.
  double stop_margin_m = 2.0;
  /// [m/s^2] maximum lateral acceleration for the curvature limit sqrt(a_lat_max / kappa) (paper
  /// IV-E "Planning"; 2 m/s^2 is a common comfort bound).
  double a_lat_max_mps2 = 2.0;
  /// [m/s] road speed limit used without a route (50 km/h, the urban default of Lane).
  double default_road_limit_mps = 13.89;
  /// [m] sampling step of the combined limit (profile s_m / v_limit_mps and limits.csv).
  double sample_step_m = 0.5;
  /// [m] without a route: sampled length beyond the last risk point / stop point.
  double extend_beyond_m = 150.0;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// One cluster of route points with occlusion risk (paper IV-E, eq. weighted average).
struct RiskCluster {
  RiskClass risk_class = RiskClass::kVehicle;
  double s_begin_m = 0.0;     ///< [m] route s of the first point with risk
  double s_end_m = 0.0;       ///< [m] route s of the last point with risk
  double weighted_s_m = 0.0;  ///< [m] p_c = sum(r_k p_k) / r_c (paper eq. weighted average)
  double total_risk = 0.0;    ///< [r_c] r_c = sum(r_k ds_k), ds_k the route length of sample k
  std::size_t num_points = 0;
  /// [m/s] v_c from the paper's eq. speed limit; +infinity when r_c < c_th_min (no limit).
  double v_limit_mps = 0.0;
  /// [m] route s range in which v_limit_mps is in force: [min(s_begin, p_c - lead), s_end]
  /// (LimitPlacement::kCluster) or [p_c - lead, p_c] (kAtPc).
  double apply_begin_m = 0.0;
  double apply_end_m = 0.0;
  bool hasLimit() const;
};

/// The combined limit v_limit(s) = min(road, curvature, cluster limits, stop-point limit).
/// Sampled for output (s_m, v_limit_mps); vLimitAt() and minOver() evaluate the pieces exactly
/// (cluster intervals and the stop curve are not smeared by the sampling).
struct SpeedLimitProfile {
  std::vector<double> s_m;          ///< [m] sample positions, uniform step from s_begin
  std::vector<double> v_limit_mps;  ///< [m/s] combined limit at s_m
  /// [m/s] road and curvature limit at s_m (the smooth part before clusters and the stop point).
  std::vector<double> base_limit_mps;
  std::vector<RiskCluster> clusters;
  std::optional<double> stop_s_m;  ///< [m] static phantom vehicle's stop point, if any
  double stop_decel_mps2 = 2.0;    ///< [m/s^2] copied from the options
  double stop_margin_m = 2.0;      ///< [m] copied from the options

  /// Combined limit at s [m/s]. Between samples the base limit is the smaller of its two
  /// neighbours (conservative); before the first / after the last sample the end value holds.
  double vLimitAt(double s_m) const;
  /// Minimum of the combined limit over [s0, s1] [m/s] (s0 <= s1), exact for the pieces.
  double minOver(double s0_m, double s1_m) const;
};

/// Builds the combined limit from the vehicle and pedestrian route risk profiles, each clustered
/// with its own law (options.vehicle / options.pedestrian); the limit is the minimum.
/// @param risk_s_m route s of each risk sample [m], non-decreasing
/// @param vehicle_risk phantom vehicle route risk density at each sample (>= 0), same size
/// @param pedestrian_risk phantom pedestrian route risk density (>= 0), same size or empty
/// @param stop_s_m the static phantom vehicle's stop point (route s) if there is one
/// @param route as the single-profile overload
/// @throws InvalidArgument as the single-profile overload.
SpeedLimitProfile computeSpeedLimits(const std::vector<double>& risk_s_m,
                                     const std::vector<double>& vehicle_risk,
                                     const std::vector<double>& pedestrian_risk,
                                     std::optional<double> stop_s_m, const Route* route,
                                     const SpeedLimitOptions& options);

/// Builds the combined limit from one risk profile taken as vehicle risk (options.vehicle).
/// @param risk_s_m route s of each risk sample [m], non-decreasing
/// @param risk occlusion risk at each sample (>= 0), same size
/// @param stop_s_m the static phantom vehicle's stop point (route s) if there is one
/// @param route nullable: with a route, curvature limit and the lanes' road limits over
///        [0, route length]; without, options.default_road_limit_mps and no curvature limit over
///        [0, max(last risk s, stop) + extend_beyond_m]
/// @throws InvalidArgument on size mismatch, non-finite values, negative risk, decreasing s,
///         or invalid options (naming the element or option).
SpeedLimitProfile computeSpeedLimits(const std::vector<double>& risk_s_m,
                                     const std::vector<double>& risk,
                                     std::optional<double> stop_s_m, const Route* route,
                                     const SpeedLimitOptions& options);

/// The limit of a frame whose risk was not assessed (a misregistered scene, see
/// risk/registration.hpp): 0 m/s on [s_begin_m, s_end_m] and beyond, i.e. stop. Two samples, no
/// clusters, no stop point; vLimitAt() and minOver() are 0 everywhere.
/// @throws InvalidArgument if the bounds are not finite or s_end_m < s_begin_m.
SpeedLimitProfile stopLimits(double s_begin_m, double s_end_m, const SpeedLimitOptions& options);

/// Route length each sample stands for (midpoint rule): ds_k = (s_{k+1} - s_{k-1}) / 2 inside,
/// the one-sided gap at the ends; `fallback_m` for a single sample. A uniform grid gives its step
/// everywhere, so r_c = sum r_k ds_k is the integral of the risk density over the cluster.
std::vector<double> sampleLengths(const std::vector<double>& s_m, double fallback_m);

/// Clusters route risk of one class (paper IV-E): points with risk > min_point_risk in s order,
/// a new cluster when the gap to the previous risky point exceeds cluster_gap_m; p_c, r_c and
/// v_c per cluster (options.law(risk_class)).
/// @throws InvalidArgument as computeSpeedLimits.
std::vector<RiskCluster> clusterRisk(const std::vector<double>& risk_s_m,
                                     const std::vector<double>& risk,
                                     const SpeedLimitOptions& options,
                                     RiskClass risk_class = RiskClass::kVehicle);

/// The paper's eq. speed limit for a cluster risk r_c [m/s]; +infinity below c_th_min.
double occlusionSpeedLimit(double total_risk, const OcclusionLaw& law);

/// Stop-point limit sqrt(2 a max(0, s_stop - margin - s)) [m/s].
double stopPointLimit(double s_m, double stop_s_m, double decel_mps2, double margin_m);

}  // namespace srq::planning
