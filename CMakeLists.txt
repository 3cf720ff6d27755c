cmake_minimum_required(VERSION 3.22)
# C is enabled because idlc emits C sources for the DDS types.
project(srq VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Off by default so that packagers, newer compilers and newer libraries are never broken by a new
# warning; scripts/build and CI turn it on.
option(SRQ_WERROR "Treat warnings in srq's own code as errors" OFF)
option(SRQ_SANITIZE "Build with -fsanitize=address,undefined,float-cast-overflow" OFF)
option(SRQ_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SRQ_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
# libFuzzer targets of every parser of outside input (tests/fuzz, scripts/fuzz). Clang only: the
# project libraries get coverage instrumentation plus address + undefined sanitizers.
option(SRQ_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
if(SRQ_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SRQ_BUILD_FUZZERS needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}; "
                      "configure with CXX=clang++ CC=clang, as scripts/fuzz does")
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(GNUInstallDirs)
include(cmake/SrqTargets.cmake)

if(SRQ_SANITIZE OR SRQ_BUILD_FUZZERS)
  # Under ASan, Eigen switches to its own aligned allocator, but Debian's prebuilt libceres frees
  # Eigen-owned memory with plain free(): every Ceres solve would be a "bad-free". glibc's malloc
  # is 16-byte aligned already, so telling Eigen so is exact, and it must hold in every unit.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(pugixml REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(base)
add_subdirectory(risk)
add_subdirectory(planning)
add_subdirectory(mapping)
add_subdirectory(idl)
add_subdirectory(services)
add_subdirectory(eval)

if(SRQ_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

# Installation: libraries + headers as the CMake package srq (srq::base, srq::lanes, srq::risk,
# srq::planning, srq::mapping), the command-line tools and the shipped configuration.
srq_install_libraries(srq_base srq_lanes srq_risk srq_planning srq_mapping)
install(EXPORT srqTargets NAMESPACE srq:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/srq)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/srqConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/srqConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/srq)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/srqConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/srqConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/srqConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/srq)
install(DIRECTORY services/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/srq/config)
install(DIRECTORY eval/config/ eval/scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/srq/eval)
install(TARGETS srq srq-perception-service srq-planner-service srq-replay srq-monitor srq-eval
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(SRQ_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
