# Tests for mapping/ (srq_test / srq_benchmark targets).
find_package(octomap REQUIRED)

srq_test(srq_mapping_tests
  SOURCES
    cloud_io_test.cpp
    preprocess_test.cpp
    occupancy_map_test.cpp
    visibility_raster_test.cpp
    grid_io_test.cpp
    mapping_pipeline_test.cpp
    visibility_evidence_test.cpp
    config_mapping_test.cpp
  DEPS srq_mapping srq_config
  LABELS mapping)

# Benchmark (not in ctest); links OctoMap directly for the plain insertPointCloud baseline.
srq_benchmark(srq_mapping_bench
  SOURCES mapping_bench.cpp
  DEPS srq_mapping octomap octomath)
