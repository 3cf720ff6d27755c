// Benchmark of the planning stage: the Ceres PJSO over an 80-knot horizon with a risk
// cluster ahead, against a plain constant-deceleration profile in the same run for scale.
//   srq_planning_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "planning/test_utils.hpp"
#include "srq/planning/risk_grid_limits.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/risk/lane_map.hpp"

namespace srq::planning {
namespace {

SpeedLimitProfile clusterScene() {
  const auto risk = test::triangularRisk(45.0, 5.0, 5.0);
  return computeSpeedLimits(risk.s_m, risk.risk, std::nullopt, nullptr, test::sceneLimitOptions());
}

void BM_PlanSpeedProfileCluster(benchmark::State& state) {
  const auto limits = clusterScene();
  const PlannerOptions o;  // dt 0.1 s, horizon 8 s: 80 intervals
  SpeedProfile p;
  for (auto _ : state) {
    p = planSpeedProfile(limits, PlannerState{0.0, 12.0, 0.0}, 12.0, o);
    benchmark::DoNotOptimize(p.v_mps.data());
  }
  state.counters["ceres_iterations"] = p.summary.iterations;
  state.counters["outer_iterations"] = p.summary.outer_iterations;
  state.counters["ok"] = p.summary.status == PlanStatus::kOk ? 1 : 0;
  state.counters["max_violation_mps"] = p.summary.max_limit_violation_mps;
}
BENCHMARK(BM_PlanSpeedProfileCluster)->Unit(benchmark::kMillisecond);

void BM_PlanSpeedProfileOpenRoad(benchmark::State& state) {
  const auto limits = computeSpeedLimits({}, {}, std::nullopt, nullptr, SpeedLimitOptions{});
  const PlannerOptions o;
  SpeedProfile p;
  for (auto _ : state) {
    p = planSpeedProfile(limits, PlannerState{0.0, 5.0, 0.0}, 12.0, o);
    benchmark::DoNotOptimize(p.v_mps.data());
  }
  state.counters["ceres_iterations"] = p.summary.iterations;
  state.counters["outer_iterations"] = p.summary.outer_iterations;
}
BENCHMARK(BM_PlanSpeedProfileOpenRoad)->Unit(benchmark::kMillisecond);

void BM_ConstantDecelerationCluster(benchmark::State& state) {
  const auto limits = clusterScene();
  const PlannerOptions o;
  for (auto _ : state) {
    auto p = constantDecelerationProfile(limits, PlannerState{0.0, 12.0, 0.0}, 12.0, o);
    benchmark::DoNotOptimize(p.v_mps.data());
  }
}
BENCHMARK(BM_ConstantDecelerationCluster)->Unit(benchmark::kMillisecond);

void BM_ComputeSpeedLimits(benchmark::State& state) {
  const auto risk = test::triangularRisk(45.0, 5.0, 5.0);
  for (auto _ : state) {
    auto p = computeSpeedLimits(risk.s_m, risk.risk, 80.0, nullptr, test::sceneLimitOptions());
    benchmark::DoNotOptimize(p.v_limit_mps.data());
  }
}
BENCHMARK(BM_ComputeSpeedLimits)->Unit(benchmark::kMillisecond);

// The planner service's added cost on the risk map: a 500 x 500 raster at 0.2 m (the shipped
// rt/occlusion_risk/grid) with class layers and a blob across a 90 m straight route; validation
// of all cells + sampling + clustering (limitsFromRiskGrid) and the sampling alone.
struct GridScene {
  LaneMap lanes{
      std::vector<Lane>{Lane{1, Polyline({{-45.0, 0.0}, {45.0, 0.0}}), 3.5, 13.89, {}, {}, false}}};
  Route route = Route::build(lanes, {1});
  risk::RiskGridLayers grid;
  GridScene() {
    grid.geometry = GridGeometry::centeredOn({0.0, 0.0}, 100.0, 100.0, 0.2);
    grid.vehicle_risk.assign(grid.geometry.cellCount(), 0.0F);
    grid.pedestrian_risk.assign(grid.geometry.cellCount(), 0.0F);
    for (int y = 240; y < 260; ++y) {
      for (int x = 300; x < 340; ++x) {
        grid.vehicle_risk[grid.geometry.linearIndex({x, y})] = 100.0F;
      }
    }
  }
};

void BM_LimitsFromRiskGrid(benchmark::State& state) {
  const GridScene g;
  const risk::RouteSamplingOptions sampling;
  const SpeedLimitOptions o;
  for (auto _ : state) {
    auto r = limitsFromRiskGrid(g.grid, g.route, std::nullopt, sampling, o);
    benchmark::DoNotOptimize(r.limits.v_limit_mps.data());
  }
}
BENCHMARK(BM_LimitsFromRiskGrid)->Unit(benchmark::kMillisecond);

void BM_SampleRouteRisk(benchmark::State& state) {
  const GridScene g;
  const risk::RouteSamplingOptions sampling;
  for (auto _ : state) {
    auto p = risk::sampleRouteRisk(g.grid, g.route.path(), sampling);
    benchmark::DoNotOptimize(p.vehicle_risk.data());
  }
}
BENCHMARK(BM_SampleRouteRisk)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace srq::planning

BENCHMARK_MAIN();
