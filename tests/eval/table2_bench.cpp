// Table 2 of the paper: mean risk computation time per frame on scenarios 1-4, for
// the proposed method (SRQ), baseline 2 (particles, N_k = 4e4) and baseline 3 (set-based), on the
// same inputs. Run:
//   build/release/tests/eval/srq_table2_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
// BM_Table2/<scenario>/<method>: every frame of the proposed method's agent-free closed-loop run
// (fast sensing, frozen eval/config/eval.yaml), i.e. the rasters and ego states Table 2 averages
// over. One iteration assesses one frame; each repetition runs a whole number of passes over all
// frames, so the time per iteration is the per-frame mean. The methods' own risk options apply
// (baseline 3 uses its T_pred).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/eval/episode.hpp"
#include "srq/eval/eval_config.hpp"
#include "srq/eval/method.hpp"
#include "srq/risk/risk_assessment.hpp"

namespace srq::eval {
namespace {

struct Frame {
  VisibilityGrid grid;
  risk::EgoState ego;
};

struct ScenarioFrames {
  Scenario scenario;
  std::vector<Frame> frames;
};

ScenarioFrames captureFrames(const std::string& file, const EvalConfig& config) {
  ScenarioFrames out;
  PreparedScenario ps = prepareScenario(loadScenario(file));
  const FramePlanner proposed =
      makePlanner(Method::kProposed, ps.scenario, config.method(Method::kProposed));
  std::vector<Frame>& frames = out.frames;
  const Scenario& sc = ps.scenario;
  const FramePlanner recording = [&](const FrameContext& ctx) {
    frames.push_back(Frame{*ctx.grid, riskEgoState(sc, ctx)});
    return proposed(ctx);
  };
  Sensor sensor(config.eval.sensing, config.mapping);
  RunDraws none;
  none.agents_enabled = false;
  runEpisode(ps, config.eval, recording, none, sensor);
  out.scenario = std::move(ps.scenario);
  return out;
}

void assessFrames(benchmark::State& state, const ScenarioFrames& sf, const MethodOptions& options,
                  risk::RiskMethod method) {
  std::size_t i = 0;
  for (auto _ : state) {
    const Frame& f = sf.frames[i];
    risk::RiskResult r =
        risk::assessRisk(sf.scenario.lanes, sf.scenario.route, f.grid, f.ego, options.risk, method);
    benchmark::DoNotOptimize(r.route_profile.risk.data());
    i = (i + 1) % sf.frames.size();
  }
  state.counters["frames"] = static_cast<double>(sf.frames.size());
}

}  // namespace
}  // namespace srq::eval

int main(int argc, char** argv) {
  using namespace srq::eval;
  benchmark::Initialize(&argc, argv);
  static std::vector<ScenarioFrames> all;
  static EvalConfig config;
  try {
    config = loadEvalConfig(std::string(SRQ_SOURCE_DIR) + "/eval/config/eval.yaml");
    for (const char* name :
         {"s1_left_turn", "s2_right_turn", "s3_straight", "s4_vehicle_occlusion"}) {
      all.push_back(
          captureFrames(std::string(SRQ_SOURCE_DIR) + "/eval/scenarios/" + name + ".yaml", config));
    }
  } catch (const srq::Error& e) {
    std::fprintf(stderr, "srq_table2_bench: %s\n", e.what());
    return 1;
  }
  struct M {
    const char* name;
    Method method;
    srq::risk::RiskMethod risk;
    int passes;  // whole passes over the frames per repetition (~0.1-0.5 s each)
  };
  const std::array<M, 3> methods = {
      {{"proposed", Method::kProposed, srq::risk::RiskMethod::kSrq, 20},
       {"baseline2", Method::kBaseline2, srq::risk::RiskMethod::kParticles, 1},
       {"baseline3", Method::kBaseline3, srq::risk::RiskMethod::kSetBased, 20}}};
  for (const ScenarioFrames& sf : all) {
    for (const M& m : methods) {
      const std::string name = "BM_Table2/" + sf.scenario.name + "/" + m.name;
      benchmark::RegisterBenchmark(
          name.c_str(),
          [&sf, m](benchmark::State& st) { assessFrames(st, sf, config.method(m.method), m.risk); })
          ->Iterations(static_cast<benchmark::IterationCount>(sf.frames.size()) * m.passes)
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
