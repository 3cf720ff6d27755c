# GoogleTest suites mirror the modules: tests/<module>/<unit>_test.cpp. Benchmarks: tests/bench/.
add_subdirectory(risk)
