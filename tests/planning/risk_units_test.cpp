// Risk units independent of the route sampling step (docs/risk_units.md): on the real AV2 scene
// (data/av2_7fab2350) halving risk.route_step_m changes neither the integral of each class's
// route risk profile nor the speed limits computed from it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "risk/av2_scene.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/risk/risk_assessment.hpp"

namespace srq::planning {
namespace {

double integral(const std::vector<double>& s_m, const std::vector<double>& r) {
  const std::vector<double> ds = sampleLengths(s_m, 0.0);
  double sum = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    sum += r[k] * ds[k];
  }
  return sum;
}

struct StepRun {
  risk::RiskResult risk;
  SpeedLimitProfile limits;
};

/// How far the pedestrian figures may move when the step halves, for a transect spacing.
struct PedestrianTolerance {
  double transect_spacing_m;  ///< [m] RiskOptions::pedestrian_transect_spacing_m
  double integral_rel;        ///< [-] of the route risk integral
  double cluster_rel;         ///< [-] of a cluster's r_c, plus
  double cluster_abs;         ///< [m^4/s]
  double limit_mps;           ///< [m/s] where a pedestrian cluster limits
};

// One transect per line (the default, the paper's sampling): approach lines sample the 0.2 m
// raster one route step apart, so the integral carries a sampling error that has no 1/step trend
// (measured 14.98, 13.28, 13.99, 13.62 m^4/s at 0.5, 0.25, 0.125, 0.0625 m; the per-sample sum
// would double at each halving). 13 %: the hidden cells behind the parked cars
// (docs/visibility.md, under-or-through rule) are ragged regions a line 0.5 m from the next
// samples unevenly. A cluster's sum moves with the step by some per cent plus a few cells' worth,
// which is most of a small cluster whose hidden cells are pockets a footprint fits in (3.53,
// 3.18, 3.54, 3.52 and 11.45, 10.10, 10.45, 10.10 m^4/s). 0.5 m/s: the graded pedestrian law
// falls 0.33 m/s per m^4/s and these clusters move by up to 1.35 m^4/s.
constexpr PedestrianTolerance kOneTransect{0.5, 0.13, 0.13, 0.4, 0.5};
// Transects 0.1 m apart (five per 0.5 m step): 13.49, 13.48, 13.47, 13.59 m^4/s, clusters 3.37,
// 3.42, 3.37, 3.49 and 10.13, 10.07, 10.11, 10.10 m^4/s, limits within 0.02 m/s.
constexpr PedestrianTolerance kFineTransects{0.1, 0.02, 0.03, 0.05, 0.15};

StepRun runAt(const risk::test::Av2Scene& av2, double step_m, const SpeedLimitOptions& lo,
              const PedestrianTolerance& pt) {
  risk::RiskOptions ro;
  ro.route_step_m = step_m;
  ro.pedestrian_transect_spacing_m = pt.transect_spacing_m;
  StepRun out;
  // As the frame pipeline runs it: vehicle raster for the vehicle stages, pedestrian raster for
  // the pedestrian zones.
  out.risk = risk::assessRisk(av2.map, av2.route, av2.grid_vehicle, av2.ego, ro,
                              risk::RiskMethod::kSrq, &av2.grid);
  std::optional<double> stop;
  if (out.risk.static_pvs) {
    stop = out.risk.static_pvs->stop_route_s_m;
  }
  const auto& p = out.risk.route_profile;
  out.limits = computeSpeedLimits(p.s_m, p.vehicle_risk, p.pedestrian_risk, stop, &av2.route, lo);
  return out;
}

void expectStepIndependent(const risk::test::Av2Scene& av2, const SpeedLimitOptions& lo,
                           const PedestrianTolerance& pt = kOneTransect) {
  const StepRun a = runAt(av2, 0.5, lo, pt);
  const StepRun b = runAt(av2, 0.25, lo, pt);
  const auto& pa = a.risk.route_profile;
  const auto& pb = b.risk.route_profile;
  const double va = integral(pa.s_m, pa.vehicle_risk);
  const double vb = integral(pb.s_m, pb.vehicle_risk);
  ASSERT_GT(va, 0.0) << "the route passes occluded cross traffic: vehicle risk expected";
  EXPECT_NEAR(vb, va, 0.02 * va) << "vehicle route risk integral [m^3/s]";
  const double qa = integral(pa.s_m, pa.pedestrian_risk);
  const double qb = integral(pb.s_m, pb.pedestrian_risk);
  ASSERT_GT(qa, 0.0) << "the scene has occluded sidewalk near the route";
  EXPECT_NEAR(qb, qa, pt.integral_rel * qa) << "pedestrian route risk integral [m^4/s]";
  // The limits wherever the ego can be: the minimum over the route ahead and the limit at every
  // metre except within 1 m of a limit's boundary (a cluster edge moves with its samples). 0.15
  // m/s where vehicles limit, the tolerance's where a pedestrian cluster does.
  constexpr double kLimitTolMps = 0.15;
  const double kPedestrianLimitTolMps = pt.limit_mps;
  const double s0 = a.risk.ego_route_s_m;
  const double s1 = av2.route.length_m();
  EXPECT_NEAR(b.limits.minOver(s0, s1), a.limits.minOver(s0, s1), kPedestrianLimitTolMps);
  std::vector<double> edges;
  std::vector<std::pair<double, double>> pedestrian_ranges;
  for (const auto* prof : {&a.limits, &b.limits}) {
    for (const RiskCluster& c : prof->clusters) {
      if (c.hasLimit()) {
        edges.push_back(c.apply_begin_m);
        edges.push_back(c.apply_end_m);
        if (c.risk_class == RiskClass::kPedestrian) {
          pedestrian_ranges.emplace_back(c.apply_begin_m, c.apply_end_m);
        }
      }
    }
  }
  const auto tolAt = [&](double s) {
    return std::any_of(pedestrian_ranges.begin(), pedestrian_ranges.end(),
                       [&](const auto& r) { return s >= r.first && s <= r.second; })
               ? kPedestrianLimitTolMps
               : kLimitTolMps;
  };
  int compared = 0;
  for (double s = s0; s <= s1; s += 1.0) {
    if (std::any_of(edges.begin(), edges.end(), [&](double e) { return std::abs(e - s) < 1.0; })) {
      continue;
    }
    EXPECT_NEAR(b.limits.vLimitAt(s), a.limits.vLimitAt(s), tolAt(s)) << "s = " << s;
    ++compared;
  }
  EXPECT_GT(compared, 20);
  // Same clusters with the same r_c and v_c (cluster edges may move by a sample).
  std::size_t limiting_a = 0;
  for (const RiskCluster& c : a.limits.clusters) {
    if (!c.hasLimit()) {
      continue;
    }
    ++limiting_a;
    const auto it = std::min_element(b.limits.clusters.begin(), b.limits.clusters.end(),
                                     [&](const auto& x, const auto& y) {
                                       return std::abs(x.weighted_s_m - c.weighted_s_m) <
                                              std::abs(y.weighted_s_m - c.weighted_s_m);
                                     });
    ASSERT_NE(it, b.limits.clusters.end());
    EXPECT_EQ(it->risk_class, c.risk_class);
    EXPECT_NEAR(it->weighted_s_m, c.weighted_s_m, 0.5);
    // Pedestrian r_c as the pedestrian integral above; vehicles within 2 %.
    const bool pedestrian = c.risk_class == RiskClass::kPedestrian;
    const double tol =
        pedestrian ? pt.cluster_rel * c.total_risk + pt.cluster_abs : 0.02 * c.total_risk;
    EXPECT_NEAR(it->total_risk, c.total_risk, tol);
    EXPECT_NEAR(it->v_limit_mps, c.v_limit_mps, pedestrian ? kPedestrianLimitTolMps : kLimitTolMps);
  }
  EXPECT_GT(limiting_a, 0U) << "some cluster must limit the speed for the test to mean something";
}

TEST(RiskUnits, HalvingTheRouteStepKeepsRiskIntegralAndLimitsOnAv2) {
  const risk::test::Av2Scene av2 = risk::test::loadAv2Scene();
  SpeedLimitOptions lo;  // the shipped defaults (services/config/srq.yaml)
  expectStepIndependent(av2, lo);
  // Thresholds where the law grades (not saturated) are the sensitive case.
  lo.vehicle.c_th_max = 1e6;
  expectStepIndependent(av2, lo);
  lo.placement = LimitPlacement::kAtPc;
  expectStepIndependent(av2, lo);
}

// Several transects per approach line take the pedestrian sampling error out: with transects
// 0.1 m apart the same halving moves the pedestrian integral by 0.1 % and its clusters by 1.5 %.
TEST(RiskUnits, FineTransectsMakeThePedestrianRiskStepIndependentOnAv2) {
  const risk::test::Av2Scene av2 = risk::test::loadAv2Scene();
  SpeedLimitOptions lo;
  expectStepIndependent(av2, lo, kFineTransects);
  lo.vehicle.c_th_max = 1e6;
  expectStepIndependent(av2, lo, kFineTransects);
  // The one-transect integral at the 0.5 m step is not within the fine tolerance of the fine
  // one: the test above could fail.
  const auto pedestrianIntegral = [&](const PedestrianTolerance& pt) {
    const auto& p = runAt(av2, 0.5, lo, pt).risk.route_profile;
    return integral(p.s_m, p.pedestrian_risk);
  };
  const double coarse = pedestrianIntegral(kOneTransect);
  const double fine = pedestrianIntegral(kFineTransects);
  EXPECT_GT(std::abs(coarse - fine), kFineTransects.integral_rel * fine);
}

}  // namespace
}  // namespace srq::planning
