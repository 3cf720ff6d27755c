#pragma once
// Reads the `planning:` section of the srq YAML config (services/config/srq.yaml) into the
// planning module's Options structs.

#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::config {

/// Reads `speed_limits:` and `optimizer:` children of the planning section, then finish()es
/// every section and validates both structs. Absent keys keep their defaults.
/// @throws ConfigError naming the file and key on an unknown key, a wrong type or an invalid value.
void readPlanningOptions(Section& planning, planning::SpeedLimitOptions& limits,
                         planning::PlannerOptions& planner);

}  // namespace srq::config
