// The one lane_map schema (services/scene.hpp): every reader of a scene goes through
// readLaneMapSection, and laneMapSectionYaml writes what it reads back.
#include "srq/services/scene.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <sstream>

#include "services/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/services/plan_input.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::services {
namespace {

using test::TempDir;
using test::writeText;

/// Reads `text` as the lane_map section of a file in `dir`; returns the source and what was
/// written to stderr (deprecation messages).
std::pair<LaneMapSource, std::string> readSection(const TempDir& dir, const std::string& text) {
  config::Section root = config::Section::fromString("lane_map: " + text, dir.file("s.yaml"));
  config::Section lm = root.child("lane_map");
  std::ostringstream err;
  std::streambuf* old = std::cerr.rdbuf(err.rdbuf());
  try {
    LaneMapSource src = readLaneMapSection(lm, dir.path().string());
    std::cerr.rdbuf(old);
    return {src, err.str()};
  } catch (...) {
    std::cerr.rdbuf(old);
    throw;
  }
}

std::string errorOf(const TempDir& dir, const std::string& text) {
  try {
    (void)readSection(dir, text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

struct SceneFixture : ::testing::Test {
  TempDir dir{"scene"};
  void SetUp() override {
    writeText(dir.file("lanes.yaml"), "version: 1\nlanes: []\n");
    writeText(dir.file("map.osm"), "<osm/>\n");
    writeText(dir.file("map.json"), "{}\n");
    writeText(dir.file("map.txt"), "\n");
  }
};

TEST_F(SceneFixture, FormatFromTheKeyOrTheExtension) {
  const auto [yaml, e1] = readSection(dir, "{file: lanes.yaml}");
  EXPECT_EQ(yaml.file, dir.file("lanes.yaml"));
  EXPECT_EQ(yaml.format, LaneMapFormat::kYaml);
  EXPECT_FALSE(yaml.origin_lat_deg.has_value());
  EXPECT_EQ(readSection(dir, "{file: map.json}").first.format, LaneMapFormat::kAv2);
  // The key wins over the extension.
  EXPECT_EQ(readSection(dir, "{file: map.txt, format: av2}").first.format, LaneMapFormat::kAv2);
  EXPECT_TRUE(e1.empty()) << e1;

  EXPECT_NE(errorOf(dir, "{file: map.txt}").find("s.yaml: lane_map.file: cannot tell the format"),
            std::string::npos);
  EXPECT_NE(errorOf(dir, "{file: lanes.yaml, format: osm}")
                .find("lane_map.format: must be yaml, lanelet2 or av2, not 'osm'"),
            std::string::npos);
  EXPECT_NE(errorOf(dir, "{file: missing.yaml}").find("lane_map.file: no such file"),
            std::string::npos);
  EXPECT_NE(errorOf(dir, "{file: lanes.yaml, colour: red}").find("unknown key(s): lane_map.colour"),
            std::string::npos);
}

// A Lanelet2 map without its origin would be projected about the default origin, kilometres from
// where the lanes are: the current schema requires it, and checks its range.
TEST_F(SceneFixture, Lanelet2NeedsAnOriginInRange) {
  const auto [l2, err] = readSection(dir, "{file: map.osm, origin: {lat: 49.5, lon: 8.25}}");
  EXPECT_EQ(l2.format, LaneMapFormat::kLanelet2);
  EXPECT_EQ(l2.lanelet2Options().origin_lat_deg, 49.5);
  EXPECT_EQ(l2.lanelet2Options().origin_lon_deg, 8.25);
  EXPECT_NE(
      errorOf(dir, "{file: map.osm}").find("lane_map.origin: is required for format lanelet2"),
      std::string::npos);
  EXPECT_NE(errorOf(dir, "{file: map.osm, origin: {lat: 95, lon: 8}}")
                .find("lane_map.origin.lat: must lie in (-85, 85) deg"),
            std::string::npos);
  EXPECT_NE(
      errorOf(dir, "{file: map.osm, origin: {lat: 49}}").find("lane_map.origin.lon: is required"),
      std::string::npos);
}

// The earlier `srq risk` keys read to the same source, each with a deprecation message naming
// the file and key; a Lanelet2 map there keeps the loader's default origin as it always did.
TEST_F(SceneFixture, DeprecatedKeysReadTheSameWithAMessage) {
  const auto [now, quiet] =
      readSection(dir, "{file: map.osm, format: lanelet2, origin: {lat: 49.0, lon: 8.4}}");
  const auto [old, msg] = readSection(
      dir, "{path: map.osm, format: lanelet2, origin_lat_deg: 49.0, origin_lon_deg: 8.4}");
  EXPECT_EQ(old.file, now.file);
  EXPECT_EQ(old.format, now.format);
  EXPECT_EQ(old.origin_lat_deg, now.origin_lat_deg);
  EXPECT_EQ(old.origin_lon_deg, now.origin_lon_deg);
  EXPECT_TRUE(quiet.empty()) << quiet;
  EXPECT_NE(msg.find("s.yaml: lane_map.path is deprecated; use lane_map.file"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("lane_map.origin_lat_deg is deprecated; use origin: {lat: .., lon: ..}"),
            std::string::npos)
      << msg;

  const auto [no_origin, msg2] = readSection(dir, "{path: map.osm}");
  EXPECT_EQ(no_origin.format, LaneMapFormat::kLanelet2);
  EXPECT_FALSE(no_origin.origin_lat_deg.has_value());
  EXPECT_EQ(no_origin.lanelet2Options().origin_lat_deg, Lanelet2Options{}.origin_lat_deg);
  EXPECT_NE(errorOf(dir, "{path: map.osm, origin_lat_deg: 91}")
                .find("lane_map.origin_lat_deg: must lie in (-85, 85) deg"),
            std::string::npos);
}

// What srq writes (plan inputs, bag manifests) reads back to the same source: the path
// absolute, the origin to the last bit.
TEST_F(SceneFixture, TheWrittenSectionReadsBackExactly) {
  LaneMapSource src;
  src.file = dir.file("map.osm");
  src.format = LaneMapFormat::kLanelet2;
  src.origin_lat_deg = 49.000000000000014;
  src.origin_lon_deg = 8.4 + 1e-13;
  const std::string yaml = laneMapSectionYaml(src);
  TempDir other{"scene_other"};
  const auto [back, err] = readSection(other, yaml);
  EXPECT_EQ(back.file, src.file) << yaml;
  EXPECT_EQ(back.format, src.format);
  EXPECT_EQ(back.origin_lat_deg, src.origin_lat_deg) << yaml;
  EXPECT_EQ(back.origin_lon_deg, src.origin_lon_deg) << yaml;
  EXPECT_TRUE(err.empty()) << err;
}

TEST_F(SceneFixture, PlanInputCarriesTheLaneMapSource) {
  PlanInput in;
  in.reason = "a \"quoted\" reason\nover two lines";
  in.lane_map.file = dir.file("map.osm");
  in.lane_map.format = LaneMapFormat::kLanelet2;
  in.lane_map.origin_lat_deg = 49.0;
  in.lane_map.origin_lon_deg = 8.4;
  in.route = {45154};
  in.ego_route_s_m = 12.5;
  const std::string path = dir.file("plan_input.yaml");
  writePlanInput(in, path);
  const PlanInput back = readPlanInput(path);
  EXPECT_EQ(back.reason, in.reason);
  EXPECT_EQ(back.lane_map.file, in.lane_map.file);
  EXPECT_EQ(back.lane_map.format, in.lane_map.format);
  EXPECT_EQ(back.lane_map.origin_lat_deg, in.lane_map.origin_lat_deg);
  EXPECT_EQ(back.route, in.route);
  EXPECT_EQ(back.ego_route_s_m, in.ego_route_s_m);
}

}  // namespace
}  // namespace srq::services
