#include "srq/eval/scenario.hpp"

#include <gtest/gtest.h>

#include "srq/base/errors.hpp"
#include "srq/services/yaml_section.hpp"
#include "test_utils.hpp"

namespace srq::eval {
namespace {

Scenario parse(const std::string& text) {
  config::Section root = config::Section::fromString(text, "<test>");
  return parseScenario(root);
}

TEST(ScenarioTest, ParsesTheMinimalScenario) {
  const Scenario sc = parse(test::crossingScenarioYaml());
  EXPECT_EQ(sc.name, "crossing");
  EXPECT_EQ(sc.paper_scenario, 3);
  EXPECT_EQ(sc.lanes.size(), 2u);
  EXPECT_NEAR(sc.route.length_m(), 100.0, 1e-9);
  ASSERT_EQ(sc.occluders.size(), 1u);
  EXPECT_TRUE(isConvexCcw(sc.occluders[0].prism.polygon_m));
  ASSERT_EQ(sc.agents.size(), 1u);
  // Paper V: vehicles uniform in [v_road, 1.5 v_road]; lane 2 is 36 km/h = 10 m/s.
  EXPECT_NEAR(sc.agents[0].speed_min_mps, 10.0, 1e-9);
  EXPECT_NEAR(sc.agents[0].speed_max_mps, 15.0, 1e-9);
}

TEST(ScenarioTest, PedestrianSpeedsFromThePaper) {
  std::string text = test::crossingScenarioYaml();
  text.replace(text.find("type: vehicle"), 13, "type: pedestrian");
  const Scenario sc = parse(text);
  EXPECT_NEAR(sc.agents[0].speed_min_mps, 4.0 / 3.6, 1e-12);
  EXPECT_NEAR(sc.agents[0].speed_max_mps, 6.0 / 3.6, 1e-12);
  EXPECT_NEAR(sc.agents[0].length_m, 0.5, 1e-12);
}

TEST(ScenarioTest, UnknownKeyIsRejected) {
  std::string text = test::crossingScenarioYaml();
  text.replace(text.find("trigger_ego_s_m"), 15, "triger_ego_s_m");
  EXPECT_THROW(parse(text), ConfigError);
  text = test::crossingScenarioYaml() + "colour: red\n";
  EXPECT_THROW(parse(text), ConfigError);
}

TEST(ScenarioTest, ConcaveOccluderAndBadRouteAreRejected) {
  std::string text = test::crossingScenarioYaml();
  text.replace(text.find("[[-40, -40], [-5, -40], [-5, -5], [-40, -5]]"), 44,
               "[[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]");
  EXPECT_THROW(parse(text), ConfigError);
  text = test::crossingScenarioYaml();
  text.replace(text.find("route: [1]"), 10, "route: [1, 2]");  // 2 is not a successor
  EXPECT_THROW(parse(text), ConfigError);
}

TEST(ScenarioTest, ArcLanesArePointsOnTheCircle) {
  const std::string text = R"(
name: arc
ego: {route: [1], goal_s_m: 5}
lanes:
  - id: 1
    arc: {center: [0, 0], radius_m: 10, start_deg: 0, end_deg: 90, step_deg: 1}
)";
  const Scenario sc = parse(text);
  // Quarter circle of radius 10: 15.708 m; 90 chords of 1 deg: 90 * 2 * 10 sin(0.5 deg).
  EXPECT_NEAR(sc.route.length_m(), 90 * 20.0 * std::sin(0.5 * std::numbers::pi / 180.0), 1e-9);
}

// Runs parse(text), expects a ConfigError whose message contains `what`.
void expectConfigError(const std::string& text, const std::string& what) {
  try {
    parse(text);
    ADD_FAILURE() << "expected ConfigError containing '" << what << "'";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

// Found while fuzzing (fuzz_scenario): an arc sweep of 1e300 deg or a step of 1e-9 deg overflowed
// the point count's int conversion (undefined behaviour, UBSan) or allocated without bound; a
// non-finite centre reached the geometry.
TEST(ScenarioTest, ArcsWithUnboundedPointCountsOrNonFiniteCentresAreRejected) {
  const std::string head =
      "name: arc\nego: {route: [1], goal_s_m: 5}\nlanes:\n  - id: 1\n    arc: ";
  expectConfigError(head + "{center: [0, 0], radius_m: 10, start_deg: 0, end_deg: 1e300}\n",
                    "lanes[0].arc.end_deg");
  expectConfigError(
      head + "{center: [0, 0], radius_m: 10, start_deg: 0, end_deg: 90, step_deg: 1e-9}\n",
      "more than 10000 points");
  expectConfigError(head + "{center: [.inf, 0], radius_m: 10, start_deg: 0, end_deg: 90}\n",
                    "lanes[0].arc.center: must be [x, y] with finite numbers");
  expectConfigError(head + "{center: [0, 0], radius_m: .inf, start_deg: 0, end_deg: 90}\n",
                    "finite and > 0");
}

// The paper's five (s1-s5) and s6, the stop-line creep, which the paper does not have.
TEST(ScenarioTest, TheSixScenarioFilesLoad) {
  const auto files = listScenarioFiles(std::string(SRQ_SOURCE_DIR) + "/eval/scenarios");
  ASSERT_EQ(files.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    const Scenario sc = loadScenario(files[static_cast<std::size_t>(k)]);
    EXPECT_EQ(sc.paper_scenario, k < 5 ? k + 1 : 0) << files[static_cast<std::size_t>(k)];
    EXPECT_FALSE(sc.agents.empty());
    EXPECT_EQ(sc.ego.stop_line_s_m.has_value(), k == 5) << files[static_cast<std::size_t>(k)];
  }
}

TEST(ScenarioTest, StopLineMustLieBetweenTheEgosFrontAndTheGoal) {
  const std::string head = "name: line\nego: {route: [1], start_s_m: 10, goal_s_m: 80, ";
  const std::string lanes = "}\nlanes:\n  - id: 1\n    points: [[0, 0], [100, 0]]\n";
  // The ego (4.8 m) starts with its front at 12.4 m.
  EXPECT_DOUBLE_EQ(*parse(head + "stop_line_s_m: 40, stop_dwell_s: 2" + lanes).ego.stop_line_s_m,
                   40.0);
  EXPECT_FALSE(parse(head.substr(0, head.size() - 2) + lanes).ego.stop_line_s_m.has_value());
  expectConfigError(head + "stop_line_s_m: 12" + lanes, "ego.stop_line_s_m");
  expectConfigError(head + "stop_line_s_m: 80" + lanes, "ego.stop_line_s_m");
  expectConfigError(head + "stop_line_s_m: 40, stop_dwell_s: -1" + lanes, "ego.stop_dwell_s");
}

}  // namespace
}  // namespace srq::eval
