# srq_eval: the closed-loop simulator that reproduces the paper's Table 1 / Table 2.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# The simulator: world, scenario files, sensing (through the mapping stage), ego, agents,
# reactive layer, metrics. Knows nothing about the methods.
srq_library(srq_eval_sim
  SOURCES
    src/shapes.cpp
    src/scenario.cpp
    src/options.cpp
    src/conflict.cpp
    src/ego_dynamics.cpp
    src/reactive.cpp
    src/lidar.cpp
    src/metrics.cpp
    src/sensing.cpp
    src/episode.cpp
  PUBLIC_DEPS srq_risk srq_config srq_mapping
)

# The four methods (risk + planning), config, batches on worker threads, tables and plots.
srq_library(srq_eval
  SOURCES
    src/method.cpp
    src/eval_config.cpp
    src/batch.cpp
    src/report.cpp
    src/sensing_compare.cpp
    src/plot.cpp
  PUBLIC_DEPS srq_eval_sim srq_planning Threads::Threads
  # PNGs go through srq_mapping's codecs plugin (srq/mapping/codecs.hpp), not imgcodecs.
  PRIVATE_DEPS srq_mapping opencv_core opencv_imgproc
)
# OpenCV's include dirs as SYSTEM (its headers warn under C++20).
target_include_directories(srq_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

srq_executable(srq-eval
  SOURCES srq_eval_main.cpp
  DEPS srq_eval CLI11::CLI11
)
target_compile_definitions(srq-eval PRIVATE SRQ_EVAL_DEFAULT_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/config/eval.yaml")
