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
  return true;
}

SrqConfig defaultConfig() { return SrqConfig{}; }

}  // namespace srq::services
