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

# The libpng/libtiff writers, read back with OpenCV's decoder (linked here directly).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
srq_test(srq_png_write_test SOURCES png_write_test.cpp
         DEPS srq_mapping opencv_core opencv_imgcodecs LABELS mapping)
target_include_directories(srq_png_write_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
srq_benchmark(srq_png_bench SOURCES png_bench.cpp
              DEPS srq_mapping opencv_core opencv_imgproc opencv_imgcodecs)
if(TARGET srq_png_bench)
  target_include_directories(srq_png_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()

# Benchmark (not in ctest); links OctoMap directly for the plain insertPointCloud baseline.
srq_benchmark(srq_mapping_bench
  SOURCES mapping_bench.cpp
  DEPS srq_mapping octomap octomath)
