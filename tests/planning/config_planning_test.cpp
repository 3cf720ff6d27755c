// Tests for services/include/srq/services/config_planning.hpp: the `planning:` section reader
// and the shipped services/config/srq.yaml.
#include "srq/services/config_planning.hpp"

#include <gtest/gtest.h>

#include <string>

#include "srq/base/errors.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::config {
namespace {

void read(const std::string& yaml, planning::SpeedLimitOptions& l, planning::PlannerOptions& p) {
  Section root = Section::fromString(yaml, "test.yaml");
  Section sec = root.child("planning");
  readPlanningOptions(sec, l, p);
}

TEST(ReadPlanningOptions, AbsentSectionKeepsDefaults) {
  planning::SpeedLimitOptions l;
  planning::PlannerOptions p;
  read("other: 1\n", l, p);
  EXPECT_DOUBLE_EQ(l.vehicle.c_th_min, planning::SpeedLimitOptions{}.vehicle.c_th_min);
  EXPECT_EQ(l.placement, planning::LimitPlacement::kCluster);
  EXPECT_DOUBLE_EQ(p.dt_s, 0.1);
}

TEST(ReadPlanningOptions, ReadsBothChildren) {
  planning::SpeedLimitOptions l;
  planning::PlannerOptions p;
  read(
      "planning:\n"
      "  speed_limits:\n    placement: p_c\n    vehicle: {c_th_min: 2.5, v_occ_min_mps: 1.5}\n"
      "    pedestrian: {c_th_max: 400.0}\n"
      "  optimizer:\n    horizon_s: 6.0\n    j_max_mps3: 1.5\n    max_outer_iterations: 12\n",
      l, p);
  EXPECT_EQ(l.placement, planning::LimitPlacement::kAtPc);
  EXPECT_DOUBLE_EQ(l.vehicle.c_th_min, 2.5);
  EXPECT_DOUBLE_EQ(l.vehicle.v_occ_min_mps, 1.5);
  EXPECT_DOUBLE_EQ(l.pedestrian.c_th_max, 400.0);
  EXPECT_DOUBLE_EQ(l.pedestrian.c_th_min, planning::SpeedLimitOptions{}.pedestrian.c_th_min);
  EXPECT_DOUBLE_EQ(p.horizon_s, 6.0);
  EXPECT_DOUBLE_EQ(p.j_max_mps3, 1.5);
  EXPECT_EQ(p.max_outer_iterations, 12);
  EXPECT_EQ(p.numIntervals(), 60);
}

TEST(ReadPlanningOptions, UnknownKeyIsNamed) {
  planning::SpeedLimitOptions l;
  planning::PlannerOptions p;
  try {
    read("planning:\n  optimizer:\n    aax_decel: 3\n", l, p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("planning.optimizer.aax_decel"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read("planning:\n  limits: {}\n", l, p), ConfigError);
}

// The single law of before the per-class split is rejected, naming the new keys: its values were
// per route sample and would change the limits by the route step if read as they are.
TEST(ReadPlanningOptions, FlatThresholdKeysNameThePerClassKeys) {
  planning::SpeedLimitOptions l;
  planning::PlannerOptions p;
  try {
    read("planning:\n  speed_limits:\n    c_th_max: 150\n", l, p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("planning.speed_limits.c_th_max"), std::string::npos) << what;
    EXPECT_NE(what.find("vehicle.c_th_max and pedestrian.c_th_max"), std::string::npos) << what;
  }
  try {
    read("planning:\n  speed_limits:\n    placement: end\n", l, p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cluster, p_c"), std::string::npos) << e.what();
  }
  try {
    read("planning:\n  speed_limits:\n    pedestrian: {c_th_min: 5, c_th_max: 1}\n", l, p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("planning.speed_limits.pedestrian.c_th_max"),
              std::string::npos)
        << e.what();
  }
}

TEST(ReadPlanningOptions, InvalidValueNamesTheKey) {
  planning::SpeedLimitOptions l;
  planning::PlannerOptions p;
  try {
    read("planning:\n  speed_limits:\n    cluster_gap_m: -1\n", l, p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("planning.speed_limits.cluster_gap_m"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read("planning:\n  optimizer:\n    dt_s: fast\n", l, p), ConfigError);
}

TEST(ReadPlanningOptions, ShippedConfigMatchesTheDefaults) {
  Section root = Section::fromFile(std::string(SRQ_SOURCE_DIR) + "/services/config/srq.yaml");
  Section sec = root.child("planning");
  planning::SpeedLimitOptions l;
  planning::PlannerOptions p;
  readPlanningOptions(sec, l, p);
  const planning::SpeedLimitOptions dl;
  const planning::PlannerOptions dp;
  for (const auto c : {planning::RiskClass::kVehicle, planning::RiskClass::kPedestrian}) {
    EXPECT_DOUBLE_EQ(l.law(c).c_th_min, dl.law(c).c_th_min);
    EXPECT_DOUBLE_EQ(l.law(c).c_th_max, dl.law(c).c_th_max);
    EXPECT_DOUBLE_EQ(l.law(c).v_occ_max_mps, dl.law(c).v_occ_max_mps);
    EXPECT_DOUBLE_EQ(l.law(c).v_occ_min_mps, dl.law(c).v_occ_min_mps);
  }
  EXPECT_EQ(l.placement, dl.placement);
  EXPECT_DOUBLE_EQ(l.stop_margin_m, dl.stop_margin_m);
  EXPECT_DOUBLE_EQ(p.w_accel, dp.w_accel);
  EXPECT_DOUBLE_EQ(p.state_constraint_weight, dp.state_constraint_weight);
  EXPECT_DOUBLE_EQ(p.kinematic_weight, dp.kinematic_weight);
  EXPECT_DOUBLE_EQ(p.bound_margin, dp.bound_margin);
  EXPECT_EQ(p.max_outer_iterations, dp.max_outer_iterations);
}

}  // namespace
}  // namespace srq::config
