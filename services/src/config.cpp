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
    o.c_th_min = m->c_th_min;
    o.c_th_max = m->c_th_max;
    o.v_occ_max_mps = m->v_occ_max_mps;
    o.v_occ_min_mps = m->v_occ_min_mps;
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
    out.speed_limits.c_th_min = m->c_th_min;
    out.speed_limits.c_th_max = m->c_th_max;
    out.speed_limits.v_occ_max_mps = m->v_occ_max_mps;
    out.speed_limits.v_occ_min_mps = m->v_occ_min_mps;
  }
  return out;
}

SrqConfig defaultConfig() { return SrqConfig{}; }

}  // namespace srq::services
