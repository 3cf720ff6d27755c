// Benchmarks of the risk stage. Run:
//   build/risk/tests/risk/srq_risk_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
// BM_Assess/<scene>/<method>: the risk stage without painting (RiskScene + nodes + zones + SRQ +
// route profile), scenes 0 T-junction, 1 lead vehicle, 2 street parking, 3 side lane, 4 AV2
// (its vehicle and pedestrian rasters, as the frame pipeline passes them).
// BM_LanesNear/<tiles>/<index>: lanes within 60 m of the AV2 ego on a city of tiles x tiles
// copies of the AV2 map, through LaneMap's spatial index (1) or a scan of every lane (0).
// BM_Memory/<with_risk>: the occlusion memory update on the AV2 rasters, carried over from the
// previous frame 0.1 s earlier (steady state; the first sweep's rasters twice, the update's cost
// does not depend on how much it clears), alone (0) or followed by the risk stage on its rasters
// (1); compare with BM_Assess/scene:4/method:0 of the same run (the memoryless risk stage).
// BM_AssessTransects/<spacing_cm>: the AV2 risk stage with pedestrian transects that far apart.
// BM_AssessOnMemoryRasters: the risk stage alone on the memory's rasters of that frame.
// BM_Paint: painting the RiskMap at 500 x 500 cells. BM_Scaling/<scale>/<method>: occluded area
// grown with scale (1 = base, 10 = tenfold).
#include <benchmark/benchmark.h>

#include <array>
#include <map>
#include <memory>

#include "risk/av2_scene.hpp"
#include "risk/test_utils.hpp"
#include "srq/risk/occlusion_memory.hpp"

namespace srq::risk {
namespace {

struct Inputs {
  LaneMap map;
  Route route;
  VisibilityGrid grid;
  EgoState ego;
  RiskOptions options;
  VisibilityGrid pedestrian_grid;  ///< AV2: the pedestrian raster (grid = vehicle); else empty
};

const Inputs& sceneInputs(int which) {
  static std::array<std::unique_ptr<Inputs>, 5> cache;
  if (!cache[static_cast<std::size_t>(which)]) {
    if (which == 4) {
      test::Av2Scene a = test::loadAv2Scene();
      // As FramePipeline runs it: vehicle raster for the vehicle stages, pedestrian raster for
      // the pedestrian zones.
      cache[static_cast<std::size_t>(which)] = std::make_unique<Inputs>(
          Inputs{std::move(a.map), std::move(a.route), std::move(a.grid_vehicle), a.ego,
                 RiskOptions(), std::move(a.grid)});
    } else {
      test::Scene s = which == 0   ? test::tJunctionScene()
                      : which == 1 ? test::leadVehicleScene()
                      : which == 2 ? test::streetParkingScene()
                                   : test::sideLaneAwayScene();
      cache[static_cast<std::size_t>(which)] = std::make_unique<Inputs>(
          Inputs{std::move(s.map), std::move(s.route), std::move(s.grid), s.ego, s.options, {}});
    }
  }
  return *cache[static_cast<std::size_t>(which)];
}

const Inputs& scalingInputs(int scale) {
  static std::array<std::unique_ptr<Inputs>, 11> cache;
  if (!cache[static_cast<std::size_t>(scale)]) {
    test::Scene s = test::scaledCrossingScene(scale);
    cache[static_cast<std::size_t>(scale)] = std::make_unique<Inputs>(
        Inputs{std::move(s.map), std::move(s.route), std::move(s.grid), s.ego, s.options, {}});
  }
  return *cache[static_cast<std::size_t>(scale)];
}

void run(benchmark::State& state, const Inputs& in, RiskMethod method) {
  for (auto _ : state) {
    RiskResult r = assessRisk(in.map, in.route, in.grid, in.ego, in.options, method,
                              in.pedestrian_grid.cells.empty() ? nullptr : &in.pedestrian_grid);
    benchmark::DoNotOptimize(r.route_profile.risk.data());
  }
}

void BM_Assess(benchmark::State& state) {
  const Inputs& in = sceneInputs(static_cast<int>(state.range(0)));
  run(state, in, static_cast<RiskMethod>(state.range(1)));
}
BENCHMARK(BM_Assess)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1, 2}})
    ->ArgNames({"scene", "method"})
    ->Unit(benchmark::kMicrosecond);

// BM_AssessTransects/<spacing_cm>: BM_Assess/scene:4/method:0 with the pedestrian approach lines
// averaging transects this far apart (50: one per 0.5 m step, the default; 10: five).
void BM_AssessTransects(benchmark::State& state) {
  Inputs in = sceneInputs(4);
  in.options.pedestrian_transect_spacing_m = 0.01 * static_cast<double>(state.range(0));
  run(state, in, RiskMethod::kSrq);
}
BENCHMARK(BM_AssessTransects)
    ->Arg(50)
    ->Arg(25)
    ->Arg(10)
    ->ArgName("spacing_cm")
    ->Unit(benchmark::kMicrosecond);

// The AV2 inputs with the memory on, and the memory after the first sweep (the carried state).
struct MemoryStart {
  RiskOptions options;
  OcclusionMemory prev;
};
const MemoryStart& memoryStart() {
  static const MemoryStart start = [] {
    const Inputs& in = sceneInputs(4);
    MemoryStart s{in.options, {}};
    s.options.memory.enabled = true;
    s.prev = updateOcclusionMemory(OcclusionMemory{}, in.map, in.route, in.grid, in.pedestrian_grid,
                                   in.ego, 0.0, false, s.options, s.options.memory)
                 .memory;
    return s;
  }();
  return start;
}

OcclusionMemoryUpdate secondFrame() {
  const Inputs& in = sceneInputs(4);
  const MemoryStart& ms = memoryStart();
  return updateOcclusionMemory(ms.prev, in.map, in.route, in.grid, in.pedestrian_grid, in.ego, 0.1,
                               false, ms.options, ms.options.memory);
}

void BM_Memory(benchmark::State& state) {
  const Inputs& in = sceneInputs(4);
  const bool with_risk = state.range(0) != 0;
  for (auto _ : state) {
    OcclusionMemoryUpdate u = secondFrame();
    benchmark::DoNotOptimize(u.vehicle.cells.data());
    if (with_risk) {
      RiskResult r = assessRisk(in.map, in.route, u.vehicle, in.ego, in.options, RiskMethod::kSrq,
                                &u.pedestrian);
      benchmark::DoNotOptimize(r.route_profile.risk.data());
    }
  }
  const OcclusionMemory& prev = memoryStart().prev;
  state.counters["region_cells"] = static_cast<double>(prev.pedestrian_region.cellCount());
  state.counters["lanes"] = static_cast<double>(prev.lanes.size());
}
BENCHMARK(BM_Memory)->Arg(0)->Arg(1)->ArgName("with_risk")->Unit(benchmark::kMicrosecond);

// The risk stage alone on the rasters the memory hands it (second frame of BM_Memory), for
// splitting BM_Memory/with_risk:1 into its two stages.
void BM_AssessOnMemoryRasters(benchmark::State& state) {
  const Inputs& in = sceneInputs(4);
  const OcclusionMemoryUpdate u = secondFrame();
  for (auto _ : state) {
    RiskResult r = assessRisk(in.map, in.route, u.vehicle, in.ego, in.options, RiskMethod::kSrq,
                              &u.pedestrian);
    benchmark::DoNotOptimize(r.route_profile.risk.data());
  }
}
BENCHMARK(BM_AssessOnMemoryRasters)->Unit(benchmark::kMicrosecond);

void BM_Paint(benchmark::State& state) {
  const Inputs& in = sceneInputs(static_cast<int>(state.range(0)));
  const RiskResult r = assessRisk(in.map, in.route, in.grid, in.ego, in.options);
  // 500 x 500 cells at 0.2 m around the ego.
  const GridGeometry g = GridGeometry::centeredOn(in.ego.position_m, 100.0, 100.0, 0.2);
  for (auto _ : state) {
    FloatGrid m = paintRiskMap(r, in.map, in.route, g, in.options);
    benchmark::DoNotOptimize(m.values.data());
  }
}
BENCHMARK(BM_Paint)->Arg(0)->Arg(2)->Arg(4)->ArgName("scene")->Unit(benchmark::kMicrosecond);

void BM_Scaling(benchmark::State& state) {
  const Inputs& in = scalingInputs(static_cast<int>(state.range(0)));
  run(state, in, static_cast<RiskMethod>(state.range(1)));
}
BENCHMARK(BM_Scaling)
    ->ArgsProduct({{1, 2, 5, 10}, {0, 1, 2}})
    ->ArgNames({"scale", "method"})
    ->Unit(benchmark::kMicrosecond);

// A city of tiles x tiles copies of the AV2 map, 1 km apart, with fresh lane ids.
const LaneMap& cityMap(int tiles) {
  static std::map<int, std::unique_ptr<LaneMap>> cache;
  auto& slot = cache[tiles];
  if (!slot) {
    slot = std::make_unique<LaneMap>(test::tiledCity(sceneInputs(4).map, tiles));
  }
  return *slot;
}

void BM_LanesNear(benchmark::State& state) {
  const LaneMap& map = cityMap(static_cast<int>(state.range(0)));
  const Position2d p = sceneInputs(4).ego.position_m;
  const bool indexed = state.range(1) != 0;
  std::size_t found = 0;
  for (auto _ : state) {
    if (indexed) {
      found = map.lanesNear(p, 60.0).size();
    } else {
      found = 0;
      for (const Lane& lane : map.lanes()) {
        found += lane.centerline.distanceTo(p) <= 60.0 ? 1 : 0;
      }
    }
    benchmark::DoNotOptimize(found);
  }
  state.counters["lanes"] = static_cast<double>(map.size());
  state.counters["found"] = static_cast<double>(found);
}
BENCHMARK(BM_LanesNear)
    ->ArgsProduct({{1, 10}, {0, 1}})
    ->ArgNames({"tiles", "index"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace srq::risk

BENCHMARK_MAIN();
