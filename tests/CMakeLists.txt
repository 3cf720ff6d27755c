# GoogleTest suites mirror the modules: tests/<module>/<unit>_test.cpp; benchmarks (Google
# Benchmark, never run by ctest) live beside them as <unit>_bench.cpp.
add_subdirectory(risk)
add_subdirectory(mapping)
add_subdirectory(planning)
add_subdirectory(services)
add_subdirectory(dds)
add_subdirectory(eval)
add_subdirectory(install)
