// The mapping: section reader: defaults, every key of the shipped srq.yaml, unknown keys and
// invalid values rejected with ConfigError naming the key.
#include "srq/services/config_mapping.hpp"

#include <gtest/gtest.h>

#include "srq/base/errors.hpp"

namespace srq::config {
namespace {

TEST(ConfigMapping, ShippedYamlReadsAndEqualsTheDefaults) {
  Section root = Section::fromFile(SRQ_SOURCE_DIR "/services/config/srq.yaml");
  Section sec = root.child("mapping");
  mapping::MappingOptions o;
  o.octomap.resolution_m = 0.5;  // overwritten by the file
  readMappingOptions(sec, o);
  const mapping::MappingOptions d;
  EXPECT_EQ(o.octomap.resolution_m, d.octomap.resolution_m);
  EXPECT_EQ(o.preprocess.ego_box_min_m, d.preprocess.ego_box_min_m);
  EXPECT_EQ(o.preprocess.ground_max_slope, d.preprocess.ground_max_slope);
  EXPECT_EQ(o.visibility.pedestrian_height_m, d.visibility.pedestrian_height_m);
  EXPECT_EQ(o.visibility.degenerate_min_points, d.visibility.degenerate_min_points);
  EXPECT_EQ(o.octomap.free_space, d.octomap.free_space);
  EXPECT_EQ(o.visibility.closing_radius_cells, d.visibility.closing_radius_cells);
  EXPECT_EQ(o.parallel_evidence, d.parallel_evidence);
}

TEST(ConfigMapping, ValuesAndEnumsAreRead) {
  Section root = Section::fromString(
      "mapping:\n  octomap:\n    free_space: ray_cast\n    resolution_m: 0.4\n"
      "  preprocess:\n    ego_box_max_m: [3, 1.2, 0.5]\n  visibility:\n    size_x_m: 60\n",
      "t.yaml");
  Section sec = root.child("mapping");
  mapping::MappingOptions o;
  readMappingOptions(sec, o);
  EXPECT_EQ(o.octomap.free_space, mapping::FreeSpaceMode::kRayCast);
  EXPECT_EQ(o.octomap.resolution_m, 0.4);
  EXPECT_EQ(o.preprocess.ego_box_max_m, Eigen::Vector3d(3, 1.2, 0.5));
  EXPECT_EQ(o.visibility.size_x_m, 60.0);
}

void expectConfigError(const std::string& yaml, const std::string& needle) {
  Section root = Section::fromString(yaml, "bad.yaml");
  Section sec = root.child("mapping");
  mapping::MappingOptions o;
  try {
    readMappingOptions(sec, o);
    ADD_FAILURE() << "no ConfigError for " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
}

TEST(ConfigMapping, BadKeysAndValuesAreConfigErrors) {
  expectConfigError("mapping:\n  octomap:\n    resolutoin_m: 0.2\n", "resolutoin_m");
  expectConfigError("mapping:\n  octomap:\n    free_space: magic\n", "mapping.octomap.free_space");
  expectConfigError("mapping:\n  preprocess:\n    ego_box_min_m: [1, 2]\n",
                    "mapping.preprocess.ego_box_min_m");
  // Out of range: the key path of the field Validate() names, then its message.
  expectConfigError("mapping:\n  visibility:\n    height_min_m: 3.0\n",
                    "mapping.visibility.height_min_m: must be < height_max_m");
  expectConfigError("mapping:\n  visibility:\n    behind_obstacle_margin_m: 1.0\n",
                    "mapping.visibility.behind_obstacle_margin_m: must be >= 0 and below "
                    "pedestrian_height_m and vehicle_height_m");
  expectConfigError("mapping:\n  visibility:\n    behind_obstacle_margin_m: -0.1\n",
                    "mapping.visibility.behind_obstacle_margin_m");
  expectConfigError("mapping:\n  visibility:\n    through_obstacle_shadow_m: -1\n",
                    "mapping.visibility.through_obstacle_shadow_m: must be >= 0");
  expectConfigError("mapping:\n  preprocess:\n    min_range_m: 60.0\n",
                    "mapping.preprocess.min_range_m: and max_range_m need 0 <= min_range_m");
  // A rule across subsections names the field with its subsection.
  expectConfigError("mapping:\n  visibility:\n    resolution_m: 0.05\n",
                    "mapping.visibility.resolution_m: must be at least half of "
                    "octomap.resolution_m");
  expectConfigError("mapping:\n  octomap:\n    prob_hit: high\n", "mapping.octomap.prob_hit");
  expectConfigError("mapping:\n  extra: 1\n", "extra");
}

}  // namespace
}  // namespace srq::config
