# srq_planning: speed limits from risk and the Ceres piecewise-jerk speed optimiser (paper IV-E).
# Ceres stays private: its headers appear only in src/ (cost functors, the solver), never in
# include/.
find_package(Ceres REQUIRED)

srq_library(srq_planning
  SOURCES
    src/speed_limits.cpp
    src/braking_profile.cpp
    src/speed_optimizer.cpp
    src/discomfort.cpp
    src/risk_grid_limits.cpp
  PUBLIC_DEPS srq_risk
  PRIVATE_DEPS Ceres::ceres
)
