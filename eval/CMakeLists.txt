# srq_eval: the closed-loop simulator that reproduces the paper's Table 1 / Table 2 (issue 8).
# The simulator: world, scenario files, sensing (through the mapping stage), ego, agents,
# reactive layer, metrics. Knows nothing about the methods.
srq_library(srq_eval_sim
  SOURCES
    src/shapes.cpp
    src/scenario.cpp
    src/options.cpp
    src/conflict.cpp
    src/ego_dynamics.cpp
    src/lidar.cpp
    src/metrics.cpp
    src/sensing.cpp
    src/episode.cpp
  PUBLIC_DEPS srq_risk srq_config srq_mapping
)

