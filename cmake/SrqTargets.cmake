# Project-wide compile settings for srq's own targets. Third-party headers come in through
# imported targets (SYSTEM includes), so warnings (and -Werror with SRQ_WERROR=ON) apply to project
# code only.

set(SRQ_SOURCE_DIR ${CMAKE_CURRENT_LIST_DIR}/..)
set(SRQ_DATA_DIR ${SRQ_SOURCE_DIR}/data)

function(srq_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(SRQ_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(SRQ_SANITIZE)
    # float-cast-overflow is not part of "undefined" in GCC or Clang: a double outside an int's
    # range (a far lidar return, a NaN that slipped through) converted to a cell index.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined,float-cast-overflow
                                             -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined,float-cast-overflow)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined,float-cast-overflow)
  endif()
  if(SRQ_BUILD_FUZZERS)
    # Coverage for libFuzzer without its main(); the fuzz targets link -fsanitize=fuzzer.
    target_compile_options(
      ${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow
                        -fno-omit-frame-pointer -fno-sanitize-recover=undefined,float-cast-overflow)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined,float-cast-overflow)
  endif()
endfunction()

# srq_library(name SOURCES ... DEPS ...): a module library with include/ as its public include dir.
# Every library also gets the alias srq::<name without srq_> (srq_risk -> srq::risk), the name it
# carries in the installed CMake package (see srq_install_libraries).
function(srq_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  string(REGEX REPLACE "^srq_" "" short_name ${name})
  add_library(srq::${short_name} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${short_name})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  srq_target_defaults(${name})
endfunction()

# srq_executable(name SOURCES ... DEPS ...)
function(srq_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  srq_target_defaults(${name})
endfunction()

# srq_test(name SOURCES ... DEPS ... [LABELS ...] [TIMEOUT s] [SERIAL]): a GoogleTest suite
# registered with CTest; SERIAL: ctest runs its tests alone (RUN_SERIAL).
function(srq_test name)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${SRQ_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE SRQ_DATA_DIR="${SRQ_DATA_DIR}"
                                             SRQ_SOURCE_DIR="${SRQ_SOURCE_DIR}")
  srq_target_defaults(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT}
                       LABELS "${ARG_LABELS}" RUN_SERIAL ${serial})
endfunction()

# srq_benchmark(name SOURCES ... DEPS ...): a Google Benchmark target (never run by ctest).
function(srq_benchmark name)
  if(NOT SRQ_BUILD_BENCHMARKS)
    return()
  endif()
  find_package(benchmark REQUIRED)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${SRQ_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE SRQ_DATA_DIR="${SRQ_DATA_DIR}"
                                             SRQ_SOURCE_DIR="${SRQ_SOURCE_DIR}")
  srq_target_defaults(${name})
endfunction()

# srq_install_libraries(lib ...): installs the libraries into the exported package srq::
# (find_package(srq) in another project), plus their public headers.
function(srq_install_libraries)
  install(TARGETS ${ARGN} EXPORT srqTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  foreach(lib IN LISTS ARGN)
    get_target_property(dir ${lib} SOURCE_DIR)
    install(DIRECTORY ${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
            FILES_MATCHING PATTERN "*.hpp")
  endforeach()
endfunction()
