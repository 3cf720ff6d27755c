# services/: everything that touches files, clocks, DDS and the command line.

# Config reading in one place (YAML -> Options structs, unknown keys rejected).
srq_library(srq_config
  SOURCES src/yaml_section.cpp
  PUBLIC_DEPS srq_risk yaml-cpp
)

# The `srq` command-line tool: one file per subcommand under cli/, each registering itself.
srq_executable(srq
  SOURCES
    cli/main.cpp
  DEPS srq_config CLI11::CLI11
)
