# srq_lanes: the lane-map model (lanes, successors, a spatial index), its three loaders (srq YAML,
# Lanelet2 OSM with its map projection, Argoverse 2 JSON) and routes on it (paper III: lane
# centerlines). The parsers are private, so their headers never reach users of the library.
srq_library(srq_lanes
  SOURCES
    src/lane_map.cpp
    src/route.cpp
    src/route_match.cpp
    src/lane_io.cpp
    src/lane_io_yaml.cpp
    src/lane_io_lanelet2.cpp
    src/lane_io_av2.cpp
  PUBLIC_DEPS srq_base
  PRIVATE_DEPS yaml-cpp pugixml::pugixml nlohmann_json::nlohmann_json
)

# srq_risk: the algorithms of paper IV - intersecting nodes and their classes, phantom zones,
# SRQ and the baselines, occlusion memory, risk maps and route sampling. Pure C++ over Eigen: no
# PCL, OctoMap, OpenCV or DDS headers here.
srq_library(srq_risk
  SOURCES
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
  PUBLIC_DEPS srq_lanes srq_base
)
