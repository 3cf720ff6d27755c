srq_test(srq_risk_geometry_tests
  SOURCES polyline_test.cpp route_test.cpp
  DEPS srq_risk
  LABELS risk)

# Lane map loaders (srq YAML, Lanelet2 OSM, AV2 JSON) on the bundled real maps and broken copies.
srq_test(srq_risk_lane_io_tests
  SOURCES lane_io_test.cpp
  DEPS srq_risk nlohmann_json::nlohmann_json
  LABELS risk)
