#pragma once
// The `risk:` section of the srq YAML config -> risk::RiskOptions.

#include "srq/risk/registration.hpp"
#include "srq/risk/risk_options.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::config {

/// Reads `risk:` into `out`; absent keys keep their defaults. Calls sec.finish().
/// @throws ConfigError naming file and key path for an unknown key, a wrong type, or options that
///         fail RiskOptions::IsValid()
void readRiskOptions(Section& sec, risk::RiskOptions& out);

/// Reads `registration:` into `out` (absent keys keep their defaults). Calls sec.finish().
/// @throws ConfigError as readRiskOptions, for RegistrationOptions::IsValid()
void readRegistrationOptions(Section& sec, risk::RegistrationOptions& out);

}  // namespace srq::config
