# Tests for services/ (srq_test / srq_benchmark targets).

# Offline processing (srq process): recording manifests and progress output.
srq_test(srq_recording_test SOURCES recording_test.cpp progress_test.cpp DEPS srq_recording
         LABELS services)

# Config reading (services/src/yaml_section.cpp): unknown keys, wrong types, missing files.
srq_test(srq_services_config_tests SOURCES yaml_section_test.cpp DEPS srq_config
         LABELS services)
