// The DDS service config file (srq/services/config_dds.hpp).

#include "srq/services/config_dds.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dds/test_utils.hpp"
#include "srq/base/errors.hpp"

namespace srq::services {
namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("srq_dds_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

template <typename F>
void expectConfigError(F&& f, const std::string& needle) {
  try {
    f();
    FAIL() << "expected ConfigError containing " << needle;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

const std::string kLanes = std::string(SRQ_DATA_DIR) + "/lanes/t_junction.yaml";
const std::string kRecording = std::string(SRQ_DATA_DIR) + "/samples/av2_7fab2350/recording.yaml";

TEST(DdsServiceConfig, RecordingSceneAndDdsSection) {
  const std::string path = writeFile("a.yaml",
                                     "dds:\n  domain_id: 42\n  partition: p1\n"
                                     "  max_lag_s: 2.5\n  publish_heatmap: false\n"
                                     "scene:\n  recording: " +
                                         kRecording + "\n");
  const ServiceConfig cfg = loadServiceConfig(path);
  ASSERT_TRUE(cfg.dds.domain_id.has_value());
  EXPECT_EQ(*cfg.dds.domain_id, 42U);
  EXPECT_EQ(cfg.dds.partition, "p1");
  EXPECT_DOUBLE_EQ(cfg.dds.max_lag_s, 2.5);
  EXPECT_FALSE(cfg.dds.publish_heatmap);
  ASSERT_TRUE(cfg.scene.has_value());
  EXPECT_TRUE(cfg.scene->frames.empty());
  EXPECT_EQ(cfg.scene->route.size(), 5U);
  EXPECT_TRUE(cfg.scene->clouds_in_ego_frame);
  EXPECT_DOUBLE_EQ(cfg.scene->ego_center_x_m, 1.42);
  EXPECT_FALSE(loadSceneLaneMap(cfg.scene->lane_map).lanes().empty());
}

TEST(DdsServiceConfig, InlineScene) {
  const std::string path = writeFile(
      "b.yaml", "scene:\n  lane_map: {file: " + kLanes +
                    ", format: yaml}\n  route: [1]\n  sensor: {x: 1.0, z: 1.8, yaw: 0.1}\n"
                    "  cloud_frame: sensor\n  ego: {length_m: 4.0, width_m: 1.8}\n");
  const ServiceConfig cfg = loadServiceConfig(path);
  ASSERT_TRUE(cfg.scene.has_value());
  EXPECT_FALSE(cfg.scene->clouds_in_ego_frame);
  EXPECT_NEAR(cfg.scene->sensor_pose_ego.translation().z(), 1.8, 1e-12);
  EXPECT_DOUBLE_EQ(cfg.scene->ego_length_m, 4.0);
  EXPECT_FALSE(cfg.dds.domain_id.has_value());  // default domain
}

TEST(DdsServiceConfig, UnknownKeysAndBadValuesAreRejected) {
  expectConfigError([&] { loadServiceConfig(writeFile("c.yaml", "dds:\n  domian_id: 3\n")); },
                    "domian_id");
  expectConfigError([&] { loadServiceConfig(writeFile("d.yaml", "dds:\n  domain_id: 300\n")); },
                    "domain_id");
  expectConfigError([&] { loadServiceConfig(writeFile("e.yaml", "servise: {}\n")); }, "servise");
  expectConfigError([&] { loadServiceConfig(writeFile("f.yaml", "dds:\n  history_depth: 0\n")); },
                    "history_depth");
  expectConfigError(
      [&] {
        loadServiceConfig(writeFile("g.yaml", "scene:\n  lane_map: {file: " + kLanes +
                                                  ", format: yaml}\n  route: [1]\n"
                                                  "  cloud_frame: lidar\n"));
      },
      "cloud_frame");
  expectConfigError(
      [&] { loadServiceConfig(writeFile("h.yaml", "srq_config: /nonexistent/srq.yaml\n")); },
      "srq_config");
}

TEST(DdsServiceConfig, ShippedExampleLoads) {
  const ServiceConfig cfg =
      loadServiceConfig(std::string(SRQ_SOURCE_DIR) + "/services/config/srq_service.yaml");
  EXPECT_TRUE(cfg.scene.has_value());
  std::string why;
  EXPECT_TRUE(cfg.dds.IsValid(&why)) << why;
}

TEST(DdsServiceConfig, EgoInputOdometryAndItsFrames) {
  const ServiceConfig cfg = loadServiceConfig(writeFile(
      "odom.yaml",
      "dds:\n  ego_input: odometry\n  odometry:\n    topic: rt/odom\n    frame_id: world\n"));
  EXPECT_EQ(cfg.dds.ego_input, "odometry");
  EXPECT_EQ(cfg.dds.odometry.topic, "rt/odom");
  EXPECT_EQ(cfg.dds.odometry.frame_id, "world");
  EXPECT_EQ(cfg.dds.odometry.child_frame_id, "base_link");  // default
  expectConfigError(
      [&] { loadServiceConfig(writeFile("bad_ego.yaml", "dds:\n  ego_input: tf\n")); },
      "ego_input");
  expectConfigError(
      [&] { loadServiceConfig(writeFile("bad_odom.yaml", "dds:\n  odometry:\n    frame: map\n")); },
      "frame");
  expectConfigError(
      [&] {
        loadServiceConfig(writeFile("bad_scale.yaml", "dds:\n  costmap_full_scale_risk: 0\n"));
      },
      "costmap_full_scale_risk");
  expectConfigError(
      [&] { loadServiceConfig(writeFile("bad_rel.yaml", "dds:\n  sensor_reliability: udp\n")); },
      "sensor_reliability");
  EXPECT_EQ(loadServiceConfig(writeFile("rel.yaml", "dds:\n  sensor_reliability: reliable\n"))
                .dds.sensor_reliability,
            "reliable");
}

TEST(DdsServiceConfig, RiskMapPlannerKeysAreReadAndValidated) {
  const ServiceConfig d = loadServiceConfig(writeFile("d.yaml", "dds:\n  partition: x\n"));
  EXPECT_TRUE(d.dds.publish_speed_limits);
  EXPECT_EQ(d.dds.planner_input, "limits");
  EXPECT_DOUBLE_EQ(d.dds.risk_map_corridor_half_width_m, 0.1);
  const ServiceConfig c =
      loadServiceConfig(writeFile("rm.yaml",
                                  "dds:\n  publish_speed_limits: false\n  planner_input: risk_map\n"
                                  "  risk_map_corridor_half_width_m: 0.3\n"));
  EXPECT_FALSE(c.dds.publish_speed_limits);
  EXPECT_EQ(c.dds.planner_input, "risk_map");
  EXPECT_DOUBLE_EQ(c.dds.risk_map_corridor_half_width_m, 0.3);
  expectConfigError(
      [&] { loadServiceConfig(writeFile("bad_in.yaml", "dds:\n  planner_input: grid\n")); },
      "planner_input");
  expectConfigError(
      [&] {
        loadServiceConfig(
            writeFile("bad_w.yaml", "dds:\n  risk_map_corridor_half_width_m: -0.1\n"));
      },
      "risk_map_corridor_half_width_m");
  expectConfigError(
      [&] { loadServiceConfig(writeFile("bad_b.yaml", "dds:\n  publish_speed_limits: maybe\n")); },
      "publish_speed_limits");
}

}  // namespace
}  // namespace srq::services
