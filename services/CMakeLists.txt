# services/: everything that touches files, clocks, DDS and the command line.

# Config reading in one place (YAML -> Options structs, unknown keys rejected).
srq_library(srq_config
  SOURCES src/yaml_section.cpp src/csv.cpp src/files.cpp
  PUBLIC_DEPS srq_risk yaml-cpp
)
# mapping: section reader.
target_sources(srq_config PRIVATE src/config_mapping.cpp)
target_link_libraries(srq_config PUBLIC srq_mapping)
# risk: section reader.
target_sources(srq_config PRIVATE src/config_risk.cpp)
# planning: section reader.
target_sources(srq_config PRIVATE src/config_planning.cpp)
# Heatmap PNG / float TIFF export shared by `srq risk`, `srq process` and the DDS service.
# OpenCV only inside heatmap.cpp.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
srq_library(srq_render
  SOURCES src/heatmap.cpp
  PUBLIC_DEPS srq_risk
  # Images are encoded by srq_mapping's codecs plugin (srq/mapping/codecs.hpp), not imgcodecs.
  PRIVATE_DEPS srq_mapping opencv_core opencv_imgproc
)
target_include_directories(srq_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Recording manifests and batch progress for `srq process` (offline helper).
srq_library(srq_recording
  SOURCES src/recording.cpp src/progress.cpp
  PUBLIC_DEPS srq_config Eigen3::Eigen
)
# SrqConfig: every module's Options in one value; loadConfig() reads srq.yaml through the module
# readers (offline helper).
target_sources(srq_config PRIVATE src/config.cpp src/plan_input.cpp src/scene.cpp)
target_link_libraries(srq_config PUBLIC srq_planning)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/config_risk.cpp
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/config_planning.cpp)
  set(SRQ_HAVE_CONFIG_READERS ON PARENT_SCOPE)
  set(SRQ_HAVE_CONFIG_READERS ON)
  target_sources(srq_config PRIVATE src/config_load.cpp)
endif()
# FramePipeline: one frame through mapping, risk, painting, limits and planning; shared by
# `srq process`, the DDS perception service and the simulator (offline helper).
srq_library(srq_pipeline
  SOURCES src/frame_pipeline.cpp
  PUBLIC_DEPS srq_config srq_mapping srq_risk srq_planning
)

# The `srq` command-line tool: one file per subcommand under cli/, each registering itself.
srq_executable(srq
  SOURCES
    cli/main.cpp
    cli/lanes_cmd.cpp
  DEPS srq_config CLI11::CLI11
)
# srq visibility.
target_sources(srq PRIVATE cli/visibility_cmd.cpp)
target_link_libraries(srq PRIVATE srq_mapping)
# srq srq-curve and srq risk.
target_sources(srq PRIVATE cli/srq_curve_cmd.cpp cli/risk_cmd.cpp)
target_link_libraries(srq PRIVATE srq_render)
# srq plan.
target_sources(srq PRIVATE cli/plan_cmd.cpp)
target_link_libraries(srq PRIVATE srq_planning)
# srq process.
if(SRQ_HAVE_CONFIG_READERS)
  target_sources(srq PRIVATE cli/process_cmd.cpp)
  target_link_libraries(srq PRIVATE srq_pipeline srq_recording srq_render Threads::Threads)
endif()

# DDS layer: RAII over the Cyclone C API, message holders, conversions and boundary
# validation. Service logic sees only these classes, never a raw dds_ handle.
srq_library(srq_dds
  SOURCES
    src/dds/entity.cpp
    src/dds/qos.cpp
    src/dds/participant.cpp
    src/dds/waitset.cpp
    src/dds/messages.cpp
    src/dds/convert.cpp
    src/dds/boundary.cpp
    src/dds/convert_planning.cpp
    src/dds/input_monitor.cpp
  PUBLIC_DEPS srq_idl srq_risk srq_planning Eigen3::Eigen
  PRIVATE_DEPS spdlog::spdlog
)
# DDS services' config (own YAML pointing at srq.yaml, see config_dds.hpp) and node logic.
srq_library(srq_dds_service
  SOURCES src/config_dds.cpp
  PUBLIC_DEPS srq_dds srq_config srq_recording srq_pipeline srq_render
  PRIVATE_DEPS spdlog::spdlog
)
target_sources(srq_dds_service PRIVATE
  src/dds/topics.cpp src/dds/signals.cpp src/dds/perception_node.cpp src/dds/planner_node.cpp
  src/dds/service_main.cpp src/dds/ego_input.cpp src/dds/sensor_faults.cpp)
target_link_libraries(srq_dds_service PRIVATE CLI11::CLI11)
srq_executable(srq-perception-service SOURCES srq_perception_service.cpp DEPS srq_dds_service)
srq_executable(srq-planner-service SOURCES srq_planner_service.cpp DEPS srq_dds_service)
srq_executable(srq-replay SOURCES srq_replay.cpp
  DEPS srq_dds_service srq_mapping CLI11::CLI11 spdlog::spdlog)

# ROS 2 bags (rosbag2 sqlite3 and MCAP storage, CDR, PointCloud2): `srq bag`, `srq process --bag`
# and `--bag-out`. sqlite3, zstd and lz4 headers stay inside services/src/bag/*.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SRQ_SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(SRQ_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(SRQ_LZ4 REQUIRED IMPORTED_TARGET liblz4)
srq_library(srq_bag
  SOURCES src/bag/cdr.cpp src/bag/ros_messages.cpp src/bag/pointcloud2.cpp
          src/bag/sqlite_storage.cpp src/bag/mcap_storage.cpp src/bag/bag.cpp
          src/bag/message_definitions.cpp src/bag/bag_recording.cpp
  PUBLIC_DEPS srq_recording srq_risk Eigen3::Eigen yaml-cpp
  PRIVATE_DEPS PkgConfig::SRQ_SQLITE3 PkgConfig::SRQ_ZSTD PkgConfig::SRQ_LZ4
)
# `srq process --bag-out`: the DDS services' message conversions, serialised into a bag.
srq_library(srq_bag_output
  SOURCES src/bag/process_bag_output.cpp
  PUBLIC_DEPS srq_bag srq_pipeline srq_render
  PRIVATE_DEPS srq_dds
)
target_sources(srq PRIVATE cli/bag_cmd.cpp)
target_link_libraries(srq PRIVATE srq_bag)
if(SRQ_HAVE_CONFIG_READERS)
  target_link_libraries(srq PRIVATE srq_bag_output)
endif()

# srq-monitor: prints the services' outputs one line per message, saves heatmaps (no ROS 2 needed).
srq_executable(srq-monitor SOURCES srq_monitor.cpp DEPS srq_dds_service CLI11::CLI11)
