# srq_risk: geometry, lanes, routes, node classification, phantom zones, SRQ, baselines.
# Pure C++ over Eigen (+ the lane loaders' parsers). No PCL, OctoMap, OpenCV or DDS headers here.
srq_library(srq_risk
  SOURCES
    src/polyline.cpp
    src/lane_map.cpp
    src/route.cpp
    src/grid.cpp
  PUBLIC_DEPS Eigen3::Eigen
)
