// Rendering the heatmap of the bundled sample's frame 0 (as `srq process` and the perception
// service render it) with the sample's lane map inside a city of tiles x tiles copies of it
// (BM_RenderHeatmap/tiles:1 is the sample map alone): the lanes drawn come from the map's spatial
// index around the picture, so the cost should not grow with the map.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "risk/test_utils.hpp"
#include "services/sample_input.hpp"
#include "srq/services/frame_pipeline.hpp"
#include "srq/services/heatmap.hpp"
#include "srq/services/recording.hpp"

namespace srq::services {
namespace {

struct SampleFrame {
  std::unique_ptr<FramePipeline> pipeline;
  FrameOutput out;

  SampleFrame() {
    const Recording rec = loadRecording(SRQ_DATA_DIR "/samples/av2_7fab2350");
    pipeline =
        std::make_unique<FramePipeline>(defaultConfig(), loadSceneLaneMap(rec.lane_map), rec.route);
    out = pipeline->process(test::inputOf(rec, 0));
  }
};

const SampleFrame& sampleFrame() {
  static const SampleFrame s;
  return s;
}

void BM_RenderHeatmap(benchmark::State& state) {
  const SampleFrame& s = sampleFrame();
  static std::map<int, std::unique_ptr<LaneMap>> cities;
  const int tiles = static_cast<int>(state.range(0));
  auto& city = cities[tiles];
  if (!city) {
    city = std::make_unique<LaneMap>(risk::test::tiledCity(s.pipeline->laneMap(), tiles));
  }
  HeatmapOverlay overlay;
  overlay.title = "bench";
  for (auto _ : state) {
    RgbImage img = renderHeatmap(s.out.visibility, s.out.risk_map, s.out.risk, *city,
                                 s.pipeline->route(), s.out.ego, overlay, HeatmapOptions{});
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.counters["lanes"] = static_cast<double>(city->size());
}
BENCHMARK(BM_RenderHeatmap)->Arg(1)->Arg(10)->ArgName("tiles")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace srq::services

BENCHMARK_MAIN();
