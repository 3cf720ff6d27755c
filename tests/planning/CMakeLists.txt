# Tests for planning/ (srq_test / srq_benchmark targets).
# The cost functor tests include planning/src/cost/*.hpp (Ceres stays out of public headers).
find_package(Ceres REQUIRED)

srq_test(srq_planning_tests
  SOURCES speed_limits_test.cpp speed_optimizer_test.cpp braking_profile_test.cpp
          discomfort_test.cpp cost_test.cpp risk_map_chain_test.cpp
  DEPS srq_planning Ceres::ceres
  LABELS planning)
target_include_directories(srq_planning_tests PRIVATE ${SRQ_SOURCE_DIR}/planning/src)

# The planning: section reader of srq.yaml (services/src/config_planning.cpp).
srq_test(srq_planning_config_tests
  SOURCES config_planning_test.cpp
  DEPS srq_config
  LABELS planning)

srq_benchmark(srq_planning_bench
  SOURCES planning_bench.cpp
  DEPS srq_planning)

# Risk units (docs/risk_units.md): the route step does not change the risk integral or the
# limits, on the real AV2 scene through the mapping and risk stages.
srq_test(srq_planning_units_tests
  SOURCES risk_units_test.cpp
  DEPS srq_planning srq_risk srq_mapping
  LABELS planning)
