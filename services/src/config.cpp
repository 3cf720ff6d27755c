#include "srq/services/config.hpp"

#include "srq/base/errors.hpp"

namespace srq::services {

std::optional<FieldError> SrqConfig::Validate() const {
  for (auto e : {nestedError("mapping", mapping.Validate()), nestedError("risk", risk.Validate()),
                 nestedError("planning.speed_limits", speed_limits.Validate()),
                 nestedError("planning.optimizer", planner.Validate()),
                 nestedError("registration", registration.Validate())}) {
    if (e) {
      return e;
    }
  }
  for (const auto& [name, m] :
       {std::pair{"methods.particles", &particles}, std::pair{"methods.set-based", &set_based}}) {
    planning::SpeedLimitOptions o = speed_limits;
    o.vehicle = m->vehicle;
    o.pedestrian = m->pedestrian;
    if (auto e = nestedError(name, o.Validate())) {
      return e;
    }
  }
  return std::nullopt;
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
