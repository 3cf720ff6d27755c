#pragma once
// The whole srq configuration (services/config/srq.yaml) in one value: every module's Options,
// read through the module readers (services/src/config_<module>.cpp). The offline tool, the DDS
// services and the closed-loop simulator all start from this.

#include <string>

#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/risk/risk_options.hpp"

namespace srq::services {

/// Top-level sections of srq.yaml, mirrored one to one.
struct SrqConfig {
  mapping::MappingOptions mapping;           ///< `mapping:` (preprocess, octomap, visibility)
  risk::RiskOptions risk;                    ///< `risk:`
  planning::SpeedLimitOptions speed_limits;  ///< `planning.speed_limits:`
  planning::PlannerOptions planner;          ///< `planning.optimizer:`
  /// Where the values came from ("<defaults>" or the file path), for logs and summaries.
  std::string source = "<defaults>";

  /// Every part valid; *why names the section and field of the first failure.
  bool IsValid(std::string* why) const;
};

/// The built-in defaults of every module (what an empty srq.yaml gives).
SrqConfig defaultConfig();

/// Reads a config file. Absent keys keep their defaults; unknown keys at any level (the top level
/// accepts exactly mapping, risk, planning) are rejected.
/// @throws ParseError if the file cannot be read or is not YAML; ConfigError naming the file and
///         key path for an unknown key, a wrong type or an invalid value.
SrqConfig loadConfig(const std::string& path);

/// The same from YAML text (`name` is used in messages).
SrqConfig loadConfigFromString(const std::string& yaml_text, const std::string& name);

}  // namespace srq::services
