# srq_mapping: point-cloud I/O and preprocessing (PCL), OctoMap fusion, the visibility raster.
# PCL, OctoMap and OpenCV are PRIVATE and only seen by a few .cpp files (pimpl); their imported
# targets carry SYSTEM include dirs, so -Werror never fires on third-party headers. We never call
# include_directories()/add_definitions() with PCL_* variables (that would leak them globally).
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters)
find_package(octomap REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

srq_library(srq_mapping
  SOURCES
    src/cloud_io.cpp
    src/preprocess.cpp
    src/occupancy_map.cpp
    src/visibility_raster.cpp
    src/mapping_pipeline.cpp
    src/grid_io.cpp
  PUBLIC_DEPS srq_risk Eigen3::Eigen
  PRIVATE_DEPS pcl_common pcl_io pcl_filters octomap octomath opencv_core opencv_imgproc
               opencv_imgcodecs yaml-cpp
)
