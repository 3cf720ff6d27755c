# Tests for mapping/ (srq_test / srq_benchmark targets).
find_package(octomap REQUIRED)



# Benchmark (not in ctest); links OctoMap directly for the plain insertPointCloud baseline.
srq_benchmark(srq_mapping_bench
  SOURCES mapping_bench.cpp
  DEPS srq_mapping octomap octomath)
