// Tests for services/include/srq/services/config_planning.hpp: the `planning:` section reader
// and the shipped services/config/srq.yaml.
#include "srq/services/config_planning.hpp"

#include <gtest/gtest.h>

#include <string>

#include "srq/risk/errors.hpp"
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
  EXPECT_DOUBLE_EQ(l.c_th_min, planning::SpeedLimitOptions{}.c_th_min);
  EXPECT_DOUBLE_EQ(p.dt_s, 0.1);
}

TEST(ReadPlanningOptions, ReadsBothChildren) {
  planning::SpeedLimitOptions l;
  planning::PlannerOptions p;
  read(
      "planning:\n"
      "  speed_limits:\n    c_th_min: 2.5\n    v_occ_min_mps: 1.5\n"
      "  optimizer:\n    horizon_s: 6.0\n    j_max_mps3: 1.5\n    max_outer_iterations: 12\n",
      l, p);
  EXPECT_DOUBLE_EQ(l.c_th_min, 2.5);
  EXPECT_DOUBLE_EQ(l.v_occ_min_mps, 1.5);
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
  EXPECT_DOUBLE_EQ(l.c_th_min, dl.c_th_min);
  EXPECT_DOUBLE_EQ(l.c_th_max, dl.c_th_max);
  EXPECT_DOUBLE_EQ(l.stop_margin_m, dl.stop_margin_m);
  EXPECT_DOUBLE_EQ(p.w_accel, dp.w_accel);
  EXPECT_DOUBLE_EQ(p.state_constraint_weight, dp.state_constraint_weight);
  EXPECT_DOUBLE_EQ(p.kinematic_weight, dp.kinematic_weight);
  EXPECT_DOUBLE_EQ(p.bound_margin, dp.bound_margin);
  EXPECT_EQ(p.max_outer_iterations, dp.max_outer_iterations);
}

}  // namespace
}  // namespace srq::config
