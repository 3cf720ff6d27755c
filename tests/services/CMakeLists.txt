# Tests for services/ (srq_test / srq_benchmark targets).

# Offline processing (srq process): recording manifests and progress output.
srq_test(srq_recording_test SOURCES recording_test.cpp progress_test.cpp DEPS srq_recording
         LABELS services)

# Config reading (services/src/yaml_section.cpp): unknown keys, wrong types, missing files.
srq_test(srq_services_config_tests SOURCES yaml_section_test.cpp DEPS srq_config
         LABELS services)

# The thread hand-over of srq process and the perception service.
srq_test(srq_bounded_queue_test SOURCES bounded_queue_test.cpp DEPS srq_config Threads::Threads
         LABELS services)

# The one lane_map schema (services/scene.hpp) and the plan input that carries it.
srq_test(srq_scene_test SOURCES scene_test.cpp DEPS srq_config LABELS services)

# FramePipeline on the bundled sample recording (offline helper).
srq_test(srq_frame_pipeline_test SOURCES frame_pipeline_test.cpp DEPS srq_pipeline srq_recording
         LABELS services)

# The heatmap shows risk exactly where the RiskMap has it (offline helper).
srq_test(srq_process_heatmap_test SOURCES process_heatmap_test.cpp
         DEPS srq_pipeline srq_recording srq_render LABELS services)
# SrqConfig / loadConfig and `srq process` end to end (offline helper). They need the module
# config readers; the CLI test runs the real srq binary.
if(SRQ_HAVE_CONFIG_READERS)
  srq_test(srq_config_test SOURCES config_test.cpp DEPS srq_config LABELS services)
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)
  srq_test(srq_process_cmd_test SOURCES process_cmd_test.cpp
           DEPS srq_render opencv_core opencv_imgcodecs opencv_videoio LABELS services)
  target_include_directories(srq_process_cmd_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(srq_process_cmd_test PRIVATE SRQ_BINARY="$<TARGET_FILE:srq>")
  add_dependencies(srq_process_cmd_test srq)
  # index.html in headless chromium (skips when /usr/bin/chromium is absent).
  srq_test(srq_index_html_browser_test SOURCES index_html_browser_test.cpp
           DEPS srq_render opencv_core opencv_imgcodecs LABELS services)
  target_include_directories(srq_index_html_browser_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(srq_index_html_browser_test PRIVATE SRQ_BINARY="$<TARGET_FILE:srq>")
  add_dependencies(srq_index_html_browser_test srq)
endif()

# Round-trip CSV numbers and `srq srq-curve` (the real srq binary).
srq_test(srq_csv_test SOURCES csv_test.cpp DEPS srq_config srq_risk LABELS services)
target_compile_definitions(srq_csv_test PRIVATE SRQ_BINARY="$<TARGET_FILE:srq>")
add_dependencies(srq_csv_test srq)

# Misregistered scenes and the srq risk -> srq plan hand-over, on the real samples (the real srq
# binary).
if(SRQ_HAVE_CONFIG_READERS)
  srq_test(srq_registration_cmd_test SOURCES registration_cmd_test.cpp DEPS srq_risk
           LABELS services TIMEOUT 300)
  target_compile_definitions(srq_registration_cmd_test PRIVATE SRQ_BINARY="$<TARGET_FILE:srq>")
  add_dependencies(srq_registration_cmd_test srq)
endif()

# ROS 2 bags: real rosbag2 files, round trips, bad bags, PointCloud2 layouts, the sample as a bag.
srq_test(srq_bag_test SOURCES bag_test.cpp DEPS srq_bag LABELS services)
if(SRQ_HAVE_CONFIG_READERS)
  target_compile_definitions(srq_bag_test PRIVATE SRQ_BINARY="$<TARGET_FILE:srq>")
  add_dependencies(srq_bag_test srq)
endif()

# Outputs and config hygiene of the srq tool (real binary): output folder, SIGTERM, config keys
# in every section, exact method names, `srq lanes --near`, no third-party chatter.
if(SRQ_HAVE_CONFIG_READERS)
  srq_test(srq_cli_hygiene_test SOURCES cli_hygiene_test.cpp LABELS services TIMEOUT 300)
  target_compile_definitions(srq_cli_hygiene_test PRIVATE SRQ_BINARY="$<TARGET_FILE:srq>")
  add_dependencies(srq_cli_hygiene_test srq)
endif()

# The README's error texts and examples match what the real srq binary prints.
srq_test(srq_readme_examples_test SOURCES readme_examples_test.cpp LABELS services)
target_compile_definitions(srq_readme_examples_test PRIVATE SRQ_BINARY="$<TARGET_FILE:srq>")
add_dependencies(srq_readme_examples_test srq)

# Start-up: srq maps neither PCL io nor OpenCV imgcodecs; the codecs plugin does that work and a
# missing plugin is a clear error.
add_test(NAME srq_codecs_plugin_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/codecs_plugin_test.sh $<TARGET_FILE:srq>
                 $<TARGET_FILE:srq_codecs> ${SRQ_DATA_DIR})
set_tests_properties(srq_codecs_plugin_test PROPERTIES LABELS services TIMEOUT 120)

# Whole-process start-up time (fork/exec/wait) of `srq --help` and `srq visibility` on a KITTI
# frame; SRQ_BASELINE_BINARY names another srq build to time in the same run.
srq_benchmark(srq_startup_bench SOURCES startup_bench.cpp)
if(TARGET srq_startup_bench)
  target_compile_definitions(srq_startup_bench PRIVATE SRQ_BINARY="$<TARGET_FILE:srq>")
  add_dependencies(srq_startup_bench srq)
endif()

# The planner's added cost on the risk map (sampling + clustering) against the direct route
# profile -> limits, on the bundled AV2 sample scene (docs/route_sampling.md).
srq_benchmark(srq_chain_bench SOURCES chain_bench.cpp DEPS srq_pipeline srq_recording)

# Heatmap rendering against the lane map's size (a city of copies of the sample map).
srq_benchmark(srq_heatmap_bench SOURCES heatmap_bench.cpp DEPS srq_pipeline srq_recording srq_render)
