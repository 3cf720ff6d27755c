# Tests for the DDS layer and services, ctest label `dds`.
srq_test(dds_convert_test SOURCES convert_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_boundary_test SOURCES boundary_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_ego_history_test SOURCES ego_history_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_reader_writer_test SOURCES reader_writer_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_convert_planning_test SOURCES convert_planning_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_config_test SOURCES config_dds_test.cpp DEPS srq_dds_service LABELS dds)
srq_test(dds_input_monitor_test SOURCES input_monitor_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_sensor_faults_test SOURCES sensor_faults_test.cpp DEPS srq_dds_service LABELS dds)

# Real processes on loopback DDS: the tests start the service executables themselves. SERIAL: a
# test beside them on 2 cores (sanitized mapping takes ~2 s a frame) can delay a service until a
# megabyte cloud is lost in transport.
srq_test(dds_services_test SOURCES services_test.cpp DEPS srq_dds_service srq_mapping LABELS dds
         TIMEOUT 300 SERIAL)
target_compile_definitions(dds_services_test PRIVATE
  SRQ_PERCEPTION_BIN="$<TARGET_FILE:srq-perception-service>"
  SRQ_PLANNER_BIN="$<TARGET_FILE:srq-planner-service>"
  SRQ_REPLAY_BIN="$<TARGET_FILE:srq-replay>")
add_dependencies(dds_services_test srq-perception-service srq-planner-service srq-replay)
# Sensor faults injected by srq-replay (--fault) into the same chain.
srq_test(dds_faults_test SOURCES faults_test.cpp DEPS srq_dds_service srq_mapping LABELS dds
         TIMEOUT 600)
if(SRQ_SANITIZE)
  target_compile_definitions(dds_faults_test PRIVATE SRQ_SANITIZED=1)
endif()
target_compile_definitions(dds_faults_test PRIVATE
  SRQ_PERCEPTION_BIN="$<TARGET_FILE:srq-perception-service>"
  SRQ_PLANNER_BIN="$<TARGET_FILE:srq-planner-service>"
  SRQ_REPLAY_BIN="$<TARGET_FILE:srq-replay>")
add_dependencies(dds_faults_test srq-perception-service srq-planner-service srq-replay)

# End-to-end latency benchmark (not a ctest): build target dds_latency_bench, run by hand.
srq_benchmark(dds_latency_bench SOURCES latency_bench.cpp DEPS srq_dds_service CLI11::CLI11)
if(TARGET dds_latency_bench)
  target_compile_definitions(dds_latency_bench PRIVATE
    SRQ_PERCEPTION_BIN="$<TARGET_FILE:srq-perception-service>"
    SRQ_PLANNER_BIN="$<TARGET_FILE:srq-planner-service>"
    SRQ_REPLAY_BIN="$<TARGET_FILE:srq-replay>")
  add_dependencies(dds_latency_bench srq-perception-service srq-planner-service srq-replay)
endif()

# Soak of the chain (not a ctest): build target dds_soak, run by scripts/soak.
srq_benchmark(dds_soak SOURCES soak.cpp DEPS srq_dds_service CLI11::CLI11)
if(TARGET dds_soak)
  target_compile_definitions(dds_soak PRIVATE
    SRQ_PERCEPTION_BIN="$<TARGET_FILE:srq-perception-service>"
    SRQ_PLANNER_BIN="$<TARGET_FILE:srq-planner-service>"
    SRQ_REPLAY_BIN="$<TARGET_FILE:srq-replay>")
  add_dependencies(dds_soak srq-perception-service srq-planner-service srq-replay)
endif()

# The README's DDS commands as a shell script (services, replay, srq-monitor).
# SERIAL: the pasted README flow reads best-effort clouds (as from a real lidar); a test running
# beside it on 2 cores can delay the receive thread until a megabyte cloud is lost.
srq_test(dds_readme_test SOURCES readme_dds_test.cpp DEPS srq_dds_service LABELS dds TIMEOUT 300
         SERIAL)
target_compile_definitions(dds_readme_test PRIVATE
  SRQ_MONITOR_BIN="$<TARGET_FILE:srq-monitor>"
  SRQ_REPLAY_BIN="$<TARGET_FILE:srq-replay>")
add_dependencies(dds_readme_test srq-perception-service srq-planner-service srq-replay srq-monitor)

# An independent ROS 2 subscriber: its own types generated from tests/dds/ros2_idl (the ROS 2
# message definitions), plain Cyclone C API, no srq library; it runs the services and checks the
# GridMap and costmap they publish.
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET srq_test_ros2_idl_generated FILES ${CMAKE_CURRENT_SOURCE_DIR}/ros2_idl/ros2_msgs.idl
              DEFAULT_EXTENSIBILITY final)
add_library(srq_test_ros2_idl STATIC)
target_link_libraries(srq_test_ros2_idl PRIVATE srq_test_ros2_idl_generated PUBLIC CycloneDDS::ddsc)
target_include_directories(srq_test_ros2_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(srq_test_ros2_idl srq_test_ros2_idl_generated_generate)
srq_test(dds_ros2_subscriber_test SOURCES ros2_subscriber_test.cpp DEPS srq_test_ros2_idl
         LABELS dds TIMEOUT 300)
target_compile_definitions(dds_ros2_subscriber_test PRIVATE
  SRQ_PERCEPTION_BIN="$<TARGET_FILE:srq-perception-service>"
  SRQ_REPLAY_BIN="$<TARGET_FILE:srq-replay>")
add_dependencies(dds_ros2_subscriber_test srq-perception-service srq-replay)

# Three network namespaces on a bridge (root, ip netns, veth, tc netem); skips itself elsewhere.
# SRQ_MULTIHOST_FRAMES=600 runs the full 600-frame version.
srq_test(dds_multihost_test SOURCES multihost_test.cpp DEPS srq_dds_service srq_mapping
         LABELS multihost TIMEOUT 900 SERIAL)
target_compile_definitions(dds_multihost_test PRIVATE
  SRQ_PERCEPTION_BIN="$<TARGET_FILE:srq-perception-service>"
  SRQ_PLANNER_BIN="$<TARGET_FILE:srq-planner-service>"
  SRQ_REPLAY_BIN="$<TARGET_FILE:srq-replay>")
add_dependencies(dds_multihost_test srq-perception-service srq-planner-service srq-replay)
