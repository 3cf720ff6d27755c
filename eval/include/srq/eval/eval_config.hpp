#pragma once
// The simulator's configuration file (eval/config/eval.yaml): simulator sections plus the risk,
// planning and mapping sections of srq.yaml, with per-method overrides. Read with
// srq::config::Section and the module readers of services/, so unknown keys are rejected.

#include <array>
#include <string>

#include "srq/eval/method.hpp"
#include "srq/eval/options.hpp"
#include "srq/mapping/mapping_pipeline.hpp"

namespace srq::config {
class Section;
}

namespace srq::eval {

struct EvalConfig {
  EvalOptions eval;
  mapping::MappingOptions mapping;         ///< lidar mode's mapping stage
  std::array<MethodOptions, 5> methods{};  ///< indexed by Method
  std::string source = "<defaults>";

  const MethodOptions& method(Method m) const { return methods[static_cast<std::size_t>(m)]; }
  MethodOptions& method(Method m) { return methods[static_cast<std::size_t>(m)]; }
};

/// Reads sim, ego, reactive, sensing, mapping, risk, planning and methods.<name>.{risk,planning}
/// (a method's sections override the shared ones; proposed-memory starts from proposed's options
/// with risk.memory.enabled true, then applies methods.proposed-memory). Absent keys keep the built-in defaults.
/// @throws ConfigError naming file and key on unknown keys, wrong types or invalid values.
EvalConfig readEvalConfig(config::Section& root);
/// @throws ParseError, ConfigError.
EvalConfig loadEvalConfig(const std::string& file);

}  // namespace srq::eval
