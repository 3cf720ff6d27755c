#include "srq/eval/episode.hpp"

#include <gtest/gtest.h>

#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/services/yaml_section.hpp"
#include "test_utils.hpp"

namespace srq::eval {
namespace {

PreparedScenario crossing(bool with_block) {
  std::string text = test::crossingScenarioYaml();
  if (!with_block) {
    const auto a = text.find("occluders:");
    const auto b = text.find("occluded_agents:");
    text.erase(a, b - a);
  }
  config::Section root = config::Section::fromString(text, "<test>");
  return prepareScenario(parseScenario(root));
}

// A planner that cruises at 8 m/s (baseline 1 without limits).
FramePlanner cruise(double v) {
  return [v](const FrameContext&) {
    FramePlan p;
    for (int k = 0; k <= 80; ++k) {
      p.t_s.push_back(0.1 * k);
      p.v_mps.push_back(v);
      p.a_mps2.push_back(0.0);
    }
    return p;
  };
}

EvalOptions fastOptions() {
  EvalOptions o;
  o.sensing.grid_size_m = 80.0;
  o.sensing.resolution_m = 0.5;
  return o;
}

RunDraws fixedDraws(double speed, double offset) {
  RunDraws d;
  d.speed_mps = {speed};
  d.meet_offset_s = {offset};
  return d;
}

//          | agent lane x = 1.75 (northbound)
//  ########|
//  # block#|          ego: y = -1.75 eastbound at 8 m/s, released at s = 20
//  ########|
//  ------->+------
// Without any reaction (delay longer than the run) an agent timed with offset 0 meets the ego at
// the zone's middle: a collision.
TEST(EpisodeTest, AgentTimedToMeetCollidesWithoutReaction) {
  const PreparedScenario ps = crossing(true);
  EvalOptions o = fastOptions();
  o.reactive.delay_s = 1000.0;
  Sensor sensor(o.sensing, mapping::MappingOptions{});
  const RunResult r = runEpisode(ps, o, cruise(8.0), fixedDraws(10.0, 0.0), sensor);
  EXPECT_TRUE(r.collided);
  EXPECT_GE(r.release_time_s, 0.0);
  // The ego cruised from s = 0 and was released at s = 20 (t = 2.5 s).
  EXPECT_NEAR(r.release_time_s, 2.5, 0.021);
}

// The same agent released far too late (offset +3 s): the ego is through before it arrives.
TEST(EpisodeTest, LateAgentMissesTheEgo) {
  const PreparedScenario ps = crossing(true);
  EvalOptions o = fastOptions();
  o.reactive.delay_s = 1000.0;
  Sensor sensor(o.sensing, mapping::MappingOptions{});
  const RunResult r = runEpisode(ps, o, cruise(8.0), fixedDraws(10.0, 3.0), sensor);
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(r.through);
  EXPECT_NEAR(r.through_time_s, 90.0 / 8.0, 0.03);
}

// With nothing in the way the agent is seen at release, ~4 s ahead: the shared reactive layer
// stops the ego before the zone and lets the agent pass; then the ego goes on.
TEST(EpisodeTest, ReactiveLayerYieldsToAVisibleAgent) {
  const PreparedScenario ps = crossing(false);
  EvalOptions o = fastOptions();
  Sensor sensor(o.sensing, mapping::MappingOptions{});
  const RunResult r = runEpisode(ps, o, cruise(8.0), fixedDraws(10.0, 0.0), sensor);
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(r.through);
  EXPECT_NEAR(r.first_detect_s, 2.6, 0.11);  // first frame after the release
  EXPECT_LT(r.min_speed_mps, 8.0);
}

// Replaying the agent-free run's frames gives exactly the result of recomputing them.
TEST(EpisodeTest, ReplayIsExact) {
  const PreparedScenario ps = crossing(true);
  const EvalOptions o = fastOptions();
  int calls = 0;
  FramePlanner counting = [&calls, base = cruise(8.0)](const FrameContext& c) {
    ++calls;
    return base(c);
  };
  ReplayCache cache;
  {
    Sensor s(o.sensing, mapping::MappingOptions{});
    RunDraws none;
    none.agents_enabled = false;
    EpisodeOptions eo;
    eo.record = &cache;
    runEpisode(ps, o, counting, none, s, eo);
  }
  for (double offset : {-1.0, 0.0, 1.0}) {
    Sensor s1(o.sensing, mapping::MappingOptions{});
    Sensor s2(o.sensing, mapping::MappingOptions{});
    const RunResult full = runEpisode(ps, o, counting, fixedDraws(12.0, offset), s1);
    EpisodeOptions eo;
    eo.replay = &cache;
    const RunResult replayed = runEpisode(ps, o, counting, fixedDraws(12.0, offset), s2, eo);
    EXPECT_EQ(full.collided, replayed.collided);
    EXPECT_EQ(full.through_time_s, replayed.through_time_s);
    EXPECT_EQ(full.discomfort, replayed.discomfort);
    EXPECT_EQ(full.first_detect_s, replayed.first_detect_s);
    EXPECT_LT(replayed.computed_frames, full.computed_frames);
  }
}

TEST(EpisodeTest, DrawsDependOnlyOnSeedAndRun) {
  const PreparedScenario ps = crossing(true);
  const RunDraws a = drawRun(ps.scenario, 7, 3);
  const RunDraws b = drawRun(ps.scenario, 7, 3);
  const RunDraws c = drawRun(ps.scenario, 7, 4);
  EXPECT_EQ(a.speed_mps, b.speed_mps);
  EXPECT_NE(a.speed_mps, c.speed_mps);
  // Paper V: [v_road, 1.5 v_road] with v_road = 10 m/s.
  EXPECT_GE(a.speed_mps[0], 10.0);
  EXPECT_LE(a.speed_mps[0], 15.0);
}

}  // namespace
}  // namespace srq::eval
