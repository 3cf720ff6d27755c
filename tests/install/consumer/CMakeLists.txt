# A downstream project that uses an installed srq through its CMake package, as a user would:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<srq install prefix> && cmake --build build
cmake_minimum_required(VERSION 3.22)
project(srq_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(srq 0.1 REQUIRED)
add_executable(srq_consumer main.cpp)
target_link_libraries(srq_consumer PRIVATE srq::risk)
