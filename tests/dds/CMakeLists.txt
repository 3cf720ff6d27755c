# Tests for the DDS layer and services (issue 7), ctest label `dds`.
srq_test(dds_convert_test SOURCES convert_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_boundary_test SOURCES boundary_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_reader_writer_test SOURCES reader_writer_test.cpp DEPS srq_dds LABELS dds)
srq_test(dds_convert_planning_test SOURCES convert_planning_test.cpp DEPS srq_dds LABELS dds)
