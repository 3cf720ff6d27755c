#include "srq/services/config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "srq/base/errors.hpp"

namespace srq::services {
namespace {

const std::string kShipped = SRQ_SOURCE_DIR "/services/config/srq.yaml";

std::string configError(const std::string& yaml) {
  try {
    loadConfigFromString(yaml, "my.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no ConfigError)";
}

/// Equal, doubles up to the 7 significant digits the YAML comments write (6/3.6 = 1.666667).
template <typename T>
bool same(const T& a, const T& b) {
  if constexpr (std::is_floating_point_v<T>) {
    return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b));
  } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
    return (a - b).norm() <= 1e-9;
  } else {
    return a == b;
  }
}

// The shipped srq.yaml documents the built-in defaults: every value in it equals the default of
// its Options field, so running with or without --config services/config/srq.yaml is the same.
// (Fields listed here were every field of the Options structs when this test was written.)
TEST(Config, ShippedFileLoadsAndEqualsTheDefaults) {
  const SrqConfig cfg = loadConfig(kShipped);
  const SrqConfig def = defaultConfig();
  EXPECT_EQ(cfg.source, kShipped);
  std::string why;
  EXPECT_TRUE(cfg.IsValid(&why)) << why;
// NOLINTNEXTLINE(cppcoreguidelines-macro-usage): stringifies the field and wraps EXPECT_TRUE
#define SRQ_SAME(field) \
  EXPECT_TRUE(same(cfg.field, def.field)) << #field " differs from its default"
  // mapping.preprocess (PreprocessOptions)
  SRQ_SAME(mapping.preprocess.min_range_m);
  SRQ_SAME(mapping.preprocess.max_range_m);
  SRQ_SAME(mapping.preprocess.remove_ego_box);
  SRQ_SAME(mapping.preprocess.ego_box_min_m);
  SRQ_SAME(mapping.preprocess.ego_box_max_m);
  SRQ_SAME(mapping.preprocess.voxel_leaf_m);
  SRQ_SAME(mapping.preprocess.remove_ground);
  SRQ_SAME(mapping.preprocess.ground_cell_m);
  SRQ_SAME(mapping.preprocess.ground_max_slope);
  SRQ_SAME(mapping.preprocess.ground_step_tolerance_m);
  SRQ_SAME(mapping.preprocess.ground_height_threshold_m);
  SRQ_SAME(mapping.preprocess.ground_seed_radius_m);
  SRQ_SAME(mapping.preprocess.ground_seed_min_depth_m);
  SRQ_SAME(mapping.preprocess.azimuth_bins);
  // mapping.octomap (OctoMapOptions)
  SRQ_SAME(mapping.octomap.resolution_m);
  SRQ_SAME(mapping.octomap.max_range_m);
  SRQ_SAME(mapping.octomap.prob_hit);
  SRQ_SAME(mapping.octomap.prob_miss);
  SRQ_SAME(mapping.octomap.clamping_min);
  SRQ_SAME(mapping.octomap.clamping_max);
  SRQ_SAME(mapping.octomap.occupancy_threshold);
  SRQ_SAME(mapping.octomap.free_space);
  SRQ_SAME(mapping.octomap.range_image_azimuth_bin_rad);
  SRQ_SAME(mapping.octomap.range_image_elevation_bin_rad);
  SRQ_SAME(mapping.octomap.range_image_margin_m);
  // mapping.visibility (VisibilityOptions)
  SRQ_SAME(mapping.visibility.size_x_m);
  SRQ_SAME(mapping.visibility.size_y_m);
  SRQ_SAME(mapping.visibility.resolution_m);
  SRQ_SAME(mapping.visibility.height_min_m);
  SRQ_SAME(mapping.visibility.height_max_m);
  SRQ_SAME(mapping.visibility.max_range_m);
  SRQ_SAME(mapping.visibility.pedestrian_height_m);
  SRQ_SAME(mapping.visibility.vehicle_height_m);
  SRQ_SAME(mapping.visibility.behind_obstacle_margin_m);
  SRQ_SAME(mapping.visibility.through_obstacle_shadow_m);
  SRQ_SAME(mapping.visibility.degenerate_min_points);
  SRQ_SAME(mapping.visibility.degenerate_min_azimuth_coverage);
  SRQ_SAME(mapping.visibility.min_occluder_area_m2);
  SRQ_SAME(mapping.visibility.closing_radius_cells);
  // risk (RiskOptions)
  SRQ_SAME(risk.t_pred_s);
  SRQ_SAME(risk.vehicle_v_max_mps);
  SRQ_SAME(risk.pedestrian_v_max_mps);
  SRQ_SAME(risk.node_step_m);
  SRQ_SAME(risk.search_radius_m);
  SRQ_SAME(risk.node_clearance_m);
  SRQ_SAME(risk.static_max_heading_deg);
  SRQ_SAME(risk.static_min_hidden_length_m);
  SRQ_SAME(risk.ego_max_accel_mps2);
  SRQ_SAME(risk.corridor_margin_m);
  SRQ_SAME(risk.lateral_confidence);
  SRQ_SAME(risk.lateral_cutoff_sigma);
  SRQ_SAME(risk.filter_time_s);
  SRQ_SAME(risk.filter_min_distance_m);
  SRQ_SAME(risk.pedestrians_enabled);
  SRQ_SAME(risk.pedestrian_geodesic_reach);
  SRQ_SAME(risk.pedestrian_footprint_m);
  SRQ_SAME(risk.route_step_m);
  SRQ_SAME(risk.pedestrian_transect_spacing_m);
  SRQ_SAME(risk.particle_count);
  SRQ_SAME(risk.particle_seed);
  SRQ_SAME(risk.memory.enabled);
  SRQ_SAME(risk.memory.max_gap_s);
  SRQ_SAME(risk.memory.max_ego_speed_mps);
  SRQ_SAME(risk.memory.pose_jump_tolerance_m);
  SRQ_SAME(risk.memory.pedestrian_margin_m);
  // speed_limits (SpeedLimitOptions)
  SRQ_SAME(speed_limits.cluster_gap_m);
  SRQ_SAME(speed_limits.min_point_risk);
  SRQ_SAME(speed_limits.vehicle.c_th_min);
  SRQ_SAME(speed_limits.vehicle.c_th_max);
  SRQ_SAME(speed_limits.vehicle.v_occ_max_mps);
  SRQ_SAME(speed_limits.vehicle.v_occ_min_mps);
  SRQ_SAME(speed_limits.pedestrian.c_th_min);
  SRQ_SAME(speed_limits.pedestrian.c_th_max);
  SRQ_SAME(speed_limits.pedestrian.v_occ_max_mps);
  SRQ_SAME(speed_limits.pedestrian.v_occ_min_mps);
  EXPECT_EQ(cfg.speed_limits.placement, def.speed_limits.placement);
  SRQ_SAME(speed_limits.cluster_lead_time_s);
  SRQ_SAME(speed_limits.cluster_lead_min_m);
  SRQ_SAME(speed_limits.stop_decel_mps2);
  SRQ_SAME(speed_limits.stop_margin_m);
  SRQ_SAME(speed_limits.a_lat_max_mps2);
  SRQ_SAME(speed_limits.default_road_limit_mps);
  SRQ_SAME(speed_limits.sample_step_m);
  SRQ_SAME(speed_limits.extend_beyond_m);
  // planner (PlannerOptions)
  SRQ_SAME(planner.dt_s);
  SRQ_SAME(planner.horizon_s);
  SRQ_SAME(planner.w_accel);
  SRQ_SAME(planner.w_jerk);
  SRQ_SAME(planner.w_ref_speed);
  SRQ_SAME(planner.a_min_mps2);
  SRQ_SAME(planner.a_max_mps2);
  SRQ_SAME(planner.j_min_mps3);
  SRQ_SAME(planner.j_max_mps3);
  SRQ_SAME(planner.v_ref_mps);
  SRQ_SAME(planner.limit_decel_mps2);
  SRQ_SAME(planner.limit_tolerance_mps);
  SRQ_SAME(planner.max_outer_iterations);
  SRQ_SAME(planner.plain_outer_iterations);
  SRQ_SAME(planner.max_solver_iterations);
  SRQ_SAME(planner.kinematic_weight);
  SRQ_SAME(planner.constraint_weight);
  SRQ_SAME(planner.state_constraint_weight);
  SRQ_SAME(planner.bound_margin);
  SRQ_SAME(planner.kinematic_tolerance);
  // registration (RegistrationOptions)
  SRQ_SAME(registration.lateral_tolerance_m);
  SRQ_SAME(registration.max_heading_error_rad);
  SRQ_SAME(registration.max_start_ahead_m);
  SRQ_SAME(registration.max_start_behind_m);
  SRQ_SAME(registration.max_past_end_m);
  SRQ_SAME(registration.overlap_radius_m);
  SRQ_SAME(registration.overlap_step_m);
  SRQ_SAME(registration.min_observed_lane_fraction);
  // methods (MethodLimits)
  for (const auto& [c, d] :
       {std::pair{cfg.particles, def.particles}, std::pair{cfg.set_based, def.set_based}}) {
    for (const auto& [cl, dl] :
         {std::pair{c.vehicle, d.vehicle}, std::pair{c.pedestrian, d.pedestrian}}) {
      EXPECT_TRUE(same(cl.c_th_min, dl.c_th_min));
      EXPECT_TRUE(same(cl.c_th_max, dl.c_th_max));
      EXPECT_TRUE(same(cl.v_occ_max_mps, dl.v_occ_max_mps));
      EXPECT_TRUE(same(cl.v_occ_min_mps, dl.v_occ_min_mps));
    }
  }
#undef SRQ_SAME
}

// Each risk method runs with its own occlusion thresholds; the rest of speed_limits is shared.
TEST(Config, ForMethodSwapsInTheMethodsThresholds) {
  const SrqConfig cfg = loadConfigFromString(
      "planning: {speed_limits: {stop_margin_m: 3.0}}\n"
      "methods: {set-based: {vehicle: {c_th_min: 0.0, c_th_max: 2.0, v_occ_max_mps: 1.0, "
      "v_occ_min_mps: 0.5}, pedestrian: {v_occ_min_mps: 0.25}}}\n",
      "my.yaml");
  const SrqConfig sb = cfg.forMethod(risk::RiskMethod::kSetBased);
  EXPECT_EQ(sb.speed_limits.vehicle.c_th_max, 2.0);
  EXPECT_EQ(sb.speed_limits.vehicle.v_occ_min_mps, 0.5);
  EXPECT_EQ(sb.speed_limits.pedestrian.v_occ_min_mps, 0.25);
  EXPECT_EQ(sb.speed_limits.pedestrian.c_th_max, kSetBasedLimits.pedestrian.c_th_max);
  EXPECT_EQ(sb.speed_limits.stop_margin_m, 3.0);
  const SrqConfig srq = cfg.forMethod(risk::RiskMethod::kSrq);
  EXPECT_EQ(srq.speed_limits.vehicle.c_th_max, planning::SpeedLimitOptions{}.vehicle.c_th_max);
  EXPECT_EQ(cfg.forMethod(risk::RiskMethod::kParticles).speed_limits.vehicle.c_th_min,
            kParticlesLimits.vehicle.c_th_min);
  EXPECT_EQ(configError("methods: {particle: {vehicle: {c_th_min: 1.0}}}\n"),
            "my.yaml: unknown key(s): methods.particle");
  EXPECT_NE(configError("methods: {particles: {c_th_min: 1.0}}\n")
                .find("vehicle.c_th_min and pedestrian.c_th_min"),
            std::string::npos);
  EXPECT_EQ(configError("registration: {lateral_tolerance: 1.0}\n"),
            "my.yaml: unknown key(s): registration.lateral_tolerance");
  EXPECT_NE(configError("methods: {set-based: {vehicle: {c_th_min: 5.0, c_th_max: 1.0}}}\n")
                .find("methods.set-based"),
            std::string::npos);
}

TEST(Config, EmptyTextGivesTheDefaults) {
  const SrqConfig cfg = loadConfigFromString("", "empty.yaml");
  EXPECT_EQ(cfg.risk.t_pred_s, defaultConfig().risk.t_pred_s);
  EXPECT_EQ(cfg.planner.horizon_s, defaultConfig().planner.horizon_s);
  EXPECT_EQ(cfg.source, "empty.yaml");
}

TEST(Config, ValuesOverrideTheirDefaultOnly) {
  const SrqConfig cfg = loadConfigFromString(
      "risk:\n  t_pred_s: 4.5\nmapping:\n  octomap:\n    resolution_m: 0.4\n"
      "planning:\n  optimizer:\n    horizon_s: 6.0\n",
      "override.yaml");
  EXPECT_EQ(cfg.risk.t_pred_s, 4.5);
  EXPECT_EQ(cfg.mapping.octomap.resolution_m, 0.4);
  EXPECT_EQ(cfg.planner.horizon_s, 6.0);
  EXPECT_EQ(cfg.risk.vehicle_v_max_mps, defaultConfig().risk.vehicle_v_max_mps);
  EXPECT_EQ(cfg.mapping.visibility.resolution_m, defaultConfig().mapping.visibility.resolution_m);
}

TEST(Config, MisspelledKeysAreRejectedNamingTheirPath) {
  EXPECT_NE(configError("risk:\n  t_pred: 3.0\n").find("my.yaml: unknown key(s): risk.t_pred"),
            std::string::npos);
  EXPECT_NE(configError("mapping:\n  octomap:\n    resolutoin_m: 0.2\n")
                .find("mapping.octomap.resolutoin_m"),
            std::string::npos);
  EXPECT_NE(configError("planning:\n  optimiser:\n    horizon_s: 8\n").find("planning.optimiser"),
            std::string::npos);
  EXPECT_NE(configError("riks:\n  t_pred_s: 3.0\n").find("unknown key(s): riks"),
            std::string::npos);
}

TEST(Config, WrongTypesAndInvalidValuesNameTheKey) {
  EXPECT_NE(configError("risk:\n  t_pred_s: soon\n").find("risk.t_pred_s"), std::string::npos);
  EXPECT_NE(configError("risk:\n  t_pred_s: -1.0\n").find("t_pred_s"), std::string::npos);
  EXPECT_NE(configError("mapping: [1, 2]\n").find("mapping"), std::string::npos);
  EXPECT_THROW(loadConfig(SRQ_SOURCE_DIR "/services/config/no_such_file.yaml"), ParseError);
}

TEST(Config, MemoryKeysAreReadAndValidatedLikeTheOthers) {
  const SrqConfig cfg =
      loadConfigFromString("risk:\n  memory:\n    enabled: true\n    max_gap_s: 0.3\n", "m.yaml");
  EXPECT_TRUE(cfg.risk.memory.enabled);
  EXPECT_EQ(cfg.risk.memory.max_gap_s, 0.3);
  EXPECT_FALSE(defaultConfig().risk.memory.enabled);  // `proposed` stays memoryless
  EXPECT_NE(configError("risk:\n  memory:\n    enabeld: true\n").find("risk.memory.enabeld"),
            std::string::npos);
  EXPECT_NE(configError("risk:\n  memory:\n    max_gap_s: 0\n").find("risk.memory.max_gap_s"),
            std::string::npos);
  EXPECT_NE(configError("risk:\n  memory:\n    enabled: maybe\n").find("risk.memory.enabled"),
            std::string::npos);
  SrqConfig bad = defaultConfig();
  bad.risk.memory.pedestrian_margin_m = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("memory.pedestrian_margin_m"), std::string::npos) << why;
}

// Validate() names the field with its whole path from the config's root and keeps the message
// apart, so a reader never recovers a key from prose; IsValid() reports "field message".
TEST(Config, ValidateNamesTheFieldWithItsPathApartFromTheMessage) {
  SrqConfig cfg = defaultConfig();
  std::string why;
  EXPECT_TRUE(cfg.IsValid(&why)) << why;
  EXPECT_FALSE(cfg.Validate().has_value());
  cfg.planner.dt_s = 0.0;
  auto e = cfg.Validate();
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->field, "planning.optimizer.dt_s");
  EXPECT_EQ(e->message, "must be > 0");
  EXPECT_FALSE(cfg.IsValid(&why));
  EXPECT_EQ(why, "planning.optimizer.dt_s must be > 0");
  cfg = defaultConfig();
  cfg.mapping.octomap.resolution_m = -1.0;
  e = cfg.Validate();
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->field, "mapping.octomap.resolution_m");
  EXPECT_EQ(e->message, "must be in [0.01, 10]");
  cfg = defaultConfig();
  cfg.speed_limits.pedestrian.c_th_max = cfg.speed_limits.pedestrian.c_th_min;
  e = cfg.Validate();
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->field, "planning.speed_limits.pedestrian.c_th_max");
  EXPECT_EQ(e->message, "must be finite and > c_th_min");
}

}  // namespace
}  // namespace srq::services
