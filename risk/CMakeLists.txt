# srq_risk: geometry, lanes, routes, node classification, phantom zones, SRQ, baselines.
# Pure C++ over Eigen (+ the lane loaders' parsers). No PCL, OctoMap, OpenCV or DDS headers here.
srq_library(srq_risk
  SOURCES
    src/polyline.cpp
    src/lane_map.cpp
    src/route.cpp
    src/route_match.cpp
    src/grid.cpp
    src/srq.cpp
    src/risk_options.cpp
    src/risk_scene.cpp
    src/nodes.cpp
    src/phantom_zones.cpp
    src/risk_map.cpp
    src/route_sampling.cpp
    src/baseline_common.cpp
    src/particles.cpp
    src/set_based.cpp
    src/risk_assessment.cpp
    src/registration.cpp
    src/occlusion_memory.cpp
    src/lane_io.cpp
    src/lane_io_yaml.cpp
    src/lane_io_lanelet2.cpp
    src/lane_io_av2.cpp
  PUBLIC_DEPS Eigen3::Eigen
  # Lane file parsers: private, so their headers never reach users of srq_risk.
  PRIVATE_DEPS yaml-cpp pugixml::pugixml nlohmann_json::nlohmann_json
)
