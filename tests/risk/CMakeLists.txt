srq_test(srq_risk_geometry_tests
  SOURCES polyline_test.cpp route_test.cpp route_match_test.cpp heap_test.cpp
  DEPS srq_risk
  LABELS risk)

# Lane map loaders (srq YAML, Lanelet2 OSM, AV2 JSON) on the bundled real maps and broken copies.
srq_test(srq_risk_lane_io_tests
  SOURCES lane_io_test.cpp
  DEPS srq_risk nlohmann_json::nlohmann_json
  LABELS risk)

# Risk stage: SRQ, nodes, phantom zones, assessRisk (incl. the real AV2 scene through the
# mapping pipeline) and the two baselines.
srq_test(srq_risk_tests
  SOURCES srq_test.cpp nodes_test.cpp phantom_zones_test.cpp risk_assessment_test.cpp
          baselines_test.cpp
  DEPS srq_risk srq_mapping
  LABELS risk)
# Occlusion memory: hidden agents stay inside the tracked set (property test), regrowth by hand,
# every reset rule.
srq_test(srq_occlusion_memory_tests
  SOURCES occlusion_memory_test.cpp
  DEPS srq_risk
  LABELS risk)
if(SRQ_SANITIZE)
  # The property test runs fewer random sequences under the sanitizers' ~10-50x cost.
  target_compile_definitions(srq_occlusion_memory_tests PRIVATE SRQ_SANITIZED=1)
endif()
# Baseline 2's particle filter across frames: reset = the memoryless draw bit for bit, no
# particle in light, refill from upstream at v_max, SRQ's g in a stationary scene, reset rules.
srq_test(srq_particle_filter_tests
  SOURCES particle_filter_test.cpp
  DEPS srq_risk
  LABELS risk)
srq_benchmark(srq_risk_bench
  SOURCES risk_bench.cpp
  DEPS srq_risk srq_mapping)

# The route risk profile sampled from a risk raster (hand-made grids).
srq_test(srq_route_sampling_test SOURCES route_sampling_test.cpp DEPS srq_risk LABELS risk)
