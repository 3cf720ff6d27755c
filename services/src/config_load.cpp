// loadConfig(): srq.yaml through the module readers (services/src/config_<module>.cpp).
#include "srq/base/errors.hpp"
#include "srq/services/config.hpp"
#include "srq/services/config_mapping.hpp"
#include "srq/services/config_planning.hpp"
#include "srq/services/config_risk.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::services {
namespace {

void readMethodLimits(config::Section& sec, MethodLimits& out) {
  config::readOcclusionLaws(sec, out.vehicle, out.pedestrian);
  sec.finish();
}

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
  {
    config::Section sec = root.child("registration");
    config::readRegistrationOptions(sec, cfg.registration);
  }
  {
    config::Section sec = root.child("methods");
    config::Section particles = sec.child("particles");
    readMethodLimits(particles, cfg.particles);
    config::Section set_based = sec.child("set-based");
    readMethodLimits(set_based, cfg.set_based);
    sec.finish();
  }
  root.finishValid(cfg);  // rules across sections, e.g. every method's laws
  return cfg;
}

}  // namespace

SrqConfig loadConfig(const std::string& path) {
  config::Section root = config::Section::fromFile(path);
  return readAll(root);
}

SrqConfig loadConfigFromString(const std::string& yaml_text, const std::string& name) {
  config::Section root = config::Section::fromString(yaml_text, name);
  return readAll(root);
}

}  // namespace srq::services
