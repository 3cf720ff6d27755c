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

/// Reads the per-class laws of `sec`: children `vehicle:` and `pedestrian:` with c_th_min,
/// c_th_max, v_occ_max_mps, v_occ_min_mps each (absent keys keep the values in vehicle /
/// pedestrian). The flat keys of the former single law (c_th_min, ... directly in `sec`) are
/// rejected with a message naming the new keys: their values were in the old per-sample unit
/// (docs/risk_units.md), so reading them as they are would change the limits silently.
/// Does not finish() `sec`. @throws ConfigError naming the file and key.
void readOcclusionLaws(Section& sec, planning::OcclusionLaw& vehicle,
                       planning::OcclusionLaw& pedestrian);

}  // namespace srq::config
