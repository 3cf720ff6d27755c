// The planner's added cost of planning from the risk map instead of a ready route profile, on the
// bundled AV2 sample scene (both sweeps through FramePipeline once, then each stage timed alone):
//  BM_DirectLimits        the old chain: the assessed route profile -> computeSpeedLimits
//  BM_RiskMapLimits       the one chain's limits step as the planner service runs it on a
//                         received map: validation of every cell, sampling along the route,
//                         clustering, limits (planning::riskMapLimits) on the whole raster
//  BM_RiskMapLimitsRouteGrid  the same on the perception service's rt/occlusion_risk/route_grid
//                         (the class layers cropped to risk::routeSamplingWindow, 1 m margin)
//  BM_SampleRouteRisk     the sampling alone
//  BM_ValidateRiskGrid    the validation alone (every value finite and >= 0)
//  BM_PaintRiskLayers     the producer's side: the two class layers painted (FramePipeline)
//  BM_PlanFromLimits      the Ceres plan on those limits, for scale
// Report medians of repetitions; the added cost is BM_RiskMapLimits(RouteGrid) - BM_DirectLimits.

#include <benchmark/benchmark.h>

#include <vector>

#include "services/sample_input.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/planning/risk_grid_limits.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/risk/risk_map.hpp"
#include "srq/services/config.hpp"
#include "srq/services/frame_pipeline.hpp"
#include "srq/services/recording.hpp"

namespace srq::services {
namespace {

/// The sample's second sweep (fused over both) and the chain's inputs from it.
struct SampleFrame {
  std::unique_ptr<FramePipeline> pipeline;
  FrameOutput out;
  risk::RiskGridLayers grid;  // as the planner service receives it
  planning::RiskMapFrame frame;
  planning::RiskMapChainOptions chain;

  SampleFrame() {
    const Recording rec = loadRecording(SRQ_DATA_DIR "/samples/av2_7fab2350");
    pipeline = std::make_unique<FramePipeline>(defaultConfig(),
                                               services::loadSceneLaneMap(rec.lane_map), rec.route);
    for (std::size_t k = 0; k < rec.frames.size(); ++k) {
      out = pipeline->process(test::inputOf(rec, k));
    }
    grid.geometry = out.visibility.geometry;
    grid.vehicle_risk = out.risk_layers.vehicle.values;
    grid.pedestrian_risk = out.risk_layers.pedestrian.values;
    frame.grid = &grid;
    if (out.risk.static_pvs) {
      frame.stop_m = pipeline->route().path().pointAt(out.risk.static_pvs->stop_route_s_m);
    }
    frame.ego = {out.ego_route_s_m, out.ego.speed_mps, out.ego.accel_mps2};
    const SrqConfig& cfg = pipeline->config();
    chain.sampling.step_m = cfg.risk.route_step_m;
    chain.limits = cfg.speed_limits;
    chain.planner = cfg.planner;
    // The perception service's rt/occlusion_risk/route_grid: the layers over the cells the
    // sampling reads, with the service's default 1 m margin.
    const CellWindow w =
        risk::routeSamplingWindow(grid.geometry, pipeline->route().path(), chain.sampling, 1.0);
    const FloatGrid v = cropGrid(FloatGrid{grid.geometry, grid.vehicle_risk}, w);
    route_grid.geometry = v.geometry;
    route_grid.vehicle_risk = v.values;
    route_grid.pedestrian_risk = cropGrid(FloatGrid{grid.geometry, grid.pedestrian_risk}, w).values;
    route_frame = frame;
    route_frame.grid = &route_grid;
  }
  risk::RiskGridLayers route_grid;  // the route grid
  planning::RiskMapFrame route_frame;
};

const SampleFrame& sample() {
  static const SampleFrame s;
  return s;
}

void BM_DirectLimits(benchmark::State& state) {
  const SampleFrame& s = sample();
  const risk::RouteRiskProfile& p = s.out.risk.route_profile;
  std::optional<double> stop_s;
  if (s.out.risk.static_pvs) {
    stop_s = s.out.risk.static_pvs->stop_route_s_m;
  }
  for (auto _ : state) {
    auto l = planning::computeSpeedLimits(p.s_m, p.vehicle_risk, p.pedestrian_risk, stop_s,
                                          &s.pipeline->route(), s.chain.limits);
    benchmark::DoNotOptimize(l.v_limit_mps.data());
  }
}
BENCHMARK(BM_DirectLimits)->Unit(benchmark::kMillisecond);

void BM_RiskMapLimits(benchmark::State& state) {
  const SampleFrame& s = sample();
  for (auto _ : state) {
    auto l = planning::riskMapLimits(s.frame, s.pipeline->route(), s.chain);
    benchmark::DoNotOptimize(l.limits.v_limit_mps.data());
  }
}
BENCHMARK(BM_RiskMapLimits)->Unit(benchmark::kMillisecond);

void BM_RiskMapLimitsRouteGrid(benchmark::State& state) {
  const SampleFrame& s = sample();
  for (auto _ : state) {
    auto l = planning::riskMapLimits(s.route_frame, s.pipeline->route(), s.chain);
    benchmark::DoNotOptimize(l.limits.v_limit_mps.data());
  }
  state.counters["cells"] = static_cast<double>(s.route_grid.geometry.cellCount());
  state.counters["whole_cells"] = static_cast<double>(s.grid.geometry.cellCount());
}
BENCHMARK(BM_RiskMapLimitsRouteGrid)->Unit(benchmark::kMillisecond);

void BM_SampleRouteRisk(benchmark::State& state) {
  const SampleFrame& s = sample();
  for (auto _ : state) {
    auto p = risk::sampleRouteRisk(s.grid, s.pipeline->route().path(), s.chain.sampling);
    benchmark::DoNotOptimize(p.vehicle_risk.data());
  }
}
BENCHMARK(BM_SampleRouteRisk)->Unit(benchmark::kMillisecond);

void BM_ValidateRiskGrid(benchmark::State& state) {
  const SampleFrame& s = sample();
  for (auto _ : state) {
    risk::validateRiskGrid(s.grid);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ValidateRiskGrid)->Unit(benchmark::kMillisecond);

void BM_PaintRiskLayers(benchmark::State& state) {
  const SampleFrame& s = sample();
  for (auto _ : state) {
    auto l = risk::paintRiskLayers(s.out.risk, s.pipeline->laneMap(), s.grid.geometry,
                                   s.pipeline->config().risk);
    benchmark::DoNotOptimize(l.vehicle.values.data());
  }
}
BENCHMARK(BM_PaintRiskLayers)->Unit(benchmark::kMillisecond);

void BM_PlanFromLimits(benchmark::State& state) {
  const SampleFrame& s = sample();
  for (auto _ : state) {
    auto p = planning::planFromLimits(s.out.limits, s.frame.ego, s.chain.planner);
    benchmark::DoNotOptimize(p.v_mps.data());
  }
}
BENCHMARK(BM_PlanFromLimits)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace srq::services

BENCHMARK_MAIN();
