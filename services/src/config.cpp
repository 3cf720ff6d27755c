#include "srq/services/config.hpp"

#include "srq/risk/errors.hpp"

namespace srq::services {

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
  if (!registration.IsValid(&w)) {
    return fail("registration");
  }
  for (const auto& [name, m] :
       {std::pair{"methods.particles", &particles}, std::pair{"methods.set-based", &set_based}}) {
    planning::SpeedLimitOptions o = speed_limits;
    o.vehicle = m->vehicle;
    o.pedestrian = m->pedestrian;
    if (!o.IsValid(&w)) {
      return fail(name);
    }
  }
  return true;
}

SrqConfig SrqConfig::forMethod(risk::RiskMethod method) const {
  SrqConfig out = *this;
  const MethodLimits* m = nullptr;
  switch (method) {
    case risk::RiskMethod::kSrq:
      return out;
    case risk::RiskMethod::kParticles:
      m = &particles;
      break;
    case risk::RiskMethod::kSetBased:
      m = &set_based;
      break;
  }
  if (m != nullptr) {
    out.speed_limits.vehicle = m->vehicle;
    out.speed_limits.pedestrian = m->pedestrian;
  }
  return out;
}

SrqConfig defaultConfig() { return SrqConfig{}; }

}  // namespace srq::services
