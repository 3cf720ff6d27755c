#include "srq/services/config.hpp"

#include "srq/risk/errors.hpp"
#include "srq/services/config_mapping.hpp"
#include "srq/services/config_planning.hpp"
#include "srq/services/config_risk.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::services {
namespace {

SrqConfig readAll(config::Section& root) {
  SrqConfig cfg;
  cfg.source = root.file();
  {
    config::Section sec = root.child("mapping");
    config::readMappingOptions(sec, cfg.mapping);
  }
  {
    config::Section sec = root.child("risk");
    config::readRiskOptions(sec, cfg.risk);
  }
  {
    config::Section sec = root.child("planning");
    config::readPlanningOptions(sec, cfg.speed_limits, cfg.planner);
  }
  root.finish();
  std::string why;
  if (!cfg.IsValid(&why)) {
    throw ConfigError(root.file() + ": " + why);
  }
  return cfg;
}

}  // namespace

bool SrqConfig::IsValid(std::string* why) const {
  std::string w;
  auto fail = [&](const char* section) {
    if (why != nullptr) {
      *why = std::string(section) + ": " + w;
    }
    return false;
  };
  if (!mapping.IsValid(&w)) {
    return fail("mapping");
  }
  if (!risk.IsValid(&w)) {
    return fail("risk");
  }
  if (!speed_limits.IsValid(&w)) {
    return fail("planning.speed_limits");
  }
  if (!planner.IsValid(&w)) {
    return fail("planning.optimizer");
  }
  return true;
}

SrqConfig defaultConfig() { return SrqConfig{}; }

SrqConfig loadConfig(const std::string& path) {
  config::Section root = config::Section::fromFile(path);
  return readAll(root);
}

SrqConfig loadConfigFromString(const std::string& yaml_text, const std::string& name) {
  config::Section root = config::Section::fromString(yaml_text, name);
  return readAll(root);
}

}  // namespace srq::services
