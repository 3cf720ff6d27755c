# Tests for eval/ (srq_test / srq_benchmark targets).
srq_test(srq_eval_sim_test
  SOURCES shapes_test.cpp lidar_test.cpp conflict_test.cpp ego_dynamics_test.cpp metrics_test.cpp
          scenario_test.cpp sensing_test.cpp episode_test.cpp
  DEPS srq_eval_sim
  LABELS eval
)
