# srq_mapping: point-cloud I/O and preprocessing (PCL), OctoMap fusion, the visibility raster.
# PCL, OctoMap and OpenCV are PRIVATE and only seen by a few .cpp files (pimpl); their imported
# targets carry SYSTEM include dirs, so -Werror never fires on third-party headers. We never call
# include_directories()/add_definitions() with PCL_* variables (that would leak them globally).
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters)
find_package(octomap REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
# libpng and libtiff write the heatmap/visibility PNGs and risk.tiff (png_write.cpp,
# tiff_write.cpp) without OpenCV's imgcodecs: two small libraries OpenCV's codecs use anyway.
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)

srq_library(srq_mapping
  SOURCES
    src/cloud_io.cpp
    src/preprocess.cpp
    src/occupancy_map.cpp
    src/visibility_raster.cpp
    src/mapping_pipeline.cpp
    src/grid_io.cpp
    src/opencv_logging.cpp
    src/codecs.cpp
    src/png_write.cpp
    src/tiff_write.cpp
  PUBLIC_DEPS srq_base Eigen3::Eigen
  # No pcl_io, no opencv_imgcodecs: those two (VTK, OpenNI, GDAL: ~190 shared libraries) are
  # reached only through the codecs plugin below, dlopen()ed on first use (codecs.hpp).
  PRIVATE_DEPS pcl_common pcl_filters octomap octomath opencv_core opencv_imgproc yaml-cpp
               ${CMAKE_DL_LIBS} PNG::PNG TIFF::TIFF
)
# OpenCV's include dir for the IMREAD_* constants grid_io.cpp passes (headers only).
target_include_directories(srq_mapping SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# libsrq_codecs.so: the codecs plugin (PCD reading, image encode/decode, MJPG video). Installed into
# <libdir>/srq, found beside an installed executable, in the build tree or at the install prefix.
add_library(srq_codecs MODULE plugin/srq_codecs.cpp)
target_link_libraries(srq_codecs PRIVATE pcl_common pcl_io opencv_core opencv_imgcodecs
                                         opencv_videoio)
target_include_directories(srq_codecs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_include_directories(srq_codecs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(srq_codecs PROPERTIES CXX_VISIBILITY_PRESET hidden PREFIX "lib")
srq_target_defaults(srq_codecs)
target_compile_definitions(srq_mapping PRIVATE
  SRQ_CODECS_BUILD_PATH="$<TARGET_FILE:srq_codecs>"
  SRQ_CODECS_INSTALL_PATH="${CMAKE_INSTALL_FULL_LIBDIR}/srq/libsrq_codecs.so"
  SRQ_CODECS_REL_PATH="../${CMAKE_INSTALL_LIBDIR}/srq/libsrq_codecs.so")
# Whoever links srq_mapping in this tree gets the plugin built too.
add_dependencies(srq_mapping srq_codecs)
install(TARGETS srq_codecs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/srq)
