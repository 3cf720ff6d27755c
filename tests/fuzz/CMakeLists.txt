# libFuzzer targets, one per parser of outside input (SRQ_BUILD_FUZZERS, clang only; run them
# with scripts/fuzz). The project libraries are built with -fsanitize=fuzzer-no-link,address,
# undefined,float-cast-overflow in this build tree (srq_target_defaults); each target adds
# libFuzzer's main.
# Seed corpora: corpus/<target>/, dictionaries: dict/<target>.dict (when one helps).

add_custom_target(srq_fuzzers)

# srq_fuzzer(name SOURCES ... DEPS ...): builds fuzz_<name>.
function(srq_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${SRQ_WERROR}>:-Werror>
                         -fsanitize=fuzzer,address,undefined,float-cast-overflow
                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined,float-cast-overflow)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined,float-cast-overflow)
  add_dependencies(srq_fuzzers ${target})
endfunction()

srq_fuzzer(cloud_bin SOURCES cloud_bin_fuzz.cpp DEPS srq_mapping)
srq_fuzzer(cloud_pcd SOURCES cloud_pcd_fuzz.cpp DEPS srq_mapping)
srq_fuzzer(grid_pgm SOURCES grid_pgm_fuzz.cpp DEPS srq_mapping)
srq_fuzzer(lanes_yaml SOURCES lanes_yaml_fuzz.cpp DEPS srq_lanes)
srq_fuzzer(lanes_osm SOURCES lanes_osm_fuzz.cpp DEPS srq_lanes)
srq_fuzzer(lanes_av2 SOURCES lanes_av2_fuzz.cpp DEPS srq_lanes)
srq_fuzzer(pose_csv SOURCES pose_csv_fuzz.cpp DEPS srq_recording)
srq_fuzzer(recording SOURCES recording_fuzz.cpp DEPS srq_recording)
srq_fuzzer(srq_config SOURCES srq_config_fuzz.cpp DEPS srq_config)
srq_fuzzer(service_config SOURCES service_config_fuzz.cpp DEPS srq_dds_service)
srq_fuzzer(scenario SOURCES scenario_fuzz.cpp DEPS srq_eval_sim)
srq_fuzzer(eval_config SOURCES eval_config_fuzz.cpp DEPS srq_eval)
srq_fuzzer(dds_message SOURCES dds_message_fuzz.cpp DEPS srq_dds)
srq_fuzzer(bag_storage SOURCES bag_storage_fuzz.cpp DEPS srq_bag)

