# Tests for eval/ (srq_test / srq_benchmark targets).
srq_test(srq_eval_sim_test
  SOURCES shapes_test.cpp lidar_test.cpp conflict_test.cpp ego_dynamics_test.cpp metrics_test.cpp
          scenario_test.cpp sensing_test.cpp episode_test.cpp reactive_test.cpp
  DEPS srq_eval_sim
  LABELS eval
)

# Closed-loop direction test: fewer runs under the sanitizers (5-10x slower).
srq_test(srq_eval_test
  SOURCES eval_direction_test.cpp occlusion_marks_test.cpp lidar_blind_ring_test.cpp
          stop_line_test.cpp
  DEPS srq_eval
  LABELS eval
)
# Plots (eval/src/plot.cpp): title and axis label apart, palette colours.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
srq_test(srq_eval_plot_test SOURCES plot_test.cpp DEPS srq_eval opencv_core opencv_imgcodecs
         LABELS eval)
target_include_directories(srq_eval_plot_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(SRQ_SANITIZE)
  target_compile_definitions(srq_eval_test PRIVATE SRQ_EVAL_TEST_RUNS=6)
endif()

# Table 2: risk time per frame of the proposed method and baselines 2 and 3 on the
# scenario runs' frames (Google Benchmark, not a test).
srq_benchmark(srq_table2_bench
  SOURCES table2_bench.cpp
  DEPS srq_eval)
