#pragma once
// The whole srq configuration (services/config/srq.yaml) in one value: every module's Options,
// read through the module readers (services/src/config_<module>.cpp). The offline tool, the DDS
// services and the closed-loop simulator all start from this.

#include <optional>
#include <string>

#include "srq/base/errors.hpp"
#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/risk/registration.hpp"
#include "srq/risk/risk_options.hpp"

namespace srq::services {

/// The occlusion thresholds of the speed-limit law (paper IV-E eq. speed limit) for one risk
/// method. They are in the unit of the method's route risk, which differs between methods, so
/// `srq` uses planning.speed_limits' own values and the baselines carry theirs (`methods:`).
/// Per class (`vehicle:` / `pedestrian:`), in the unit of r_c = sum r ds (docs/risk_units.md).
struct MethodLimits {
  planning::OcclusionLaw vehicle;     ///< phantom vehicle clusters
  planning::OcclusionLaw pedestrian;  ///< phantom pedestrian clusters
};

/// Defaults of `methods.particles`: the particle baseline estimates the same reachability share
/// g(s) on the same route samples as SRQ, so its risk has the SRQ scale and SRQ's thresholds.
inline constexpr MethodLimits kParticlesLimits{{50.0, 1000.0, 8.33, 2.0}, {1.0, 20.0, 8.33, 2.0}};
/// Defaults of `methods.set-based`: set-based risk is 0/1 per route sample, so r_c is the route
/// length [m] an occluded reachable set covers and any such set is a hazard. The
/// over-approximating form of the law (paper IV-E: c_th_min = 0, v_occ_max = v_occ_min) limits
/// every cluster to SRQ's v_occ_min (7.2 km/h), so the baseline is never faster than SRQ.
inline constexpr MethodLimits kSetBasedLimits{{0.0, 0.5, 2.0, 2.0}, {0.0, 0.5, 2.0, 2.0}};

/// Top-level sections of srq.yaml, mirrored one to one.
struct SrqConfig : Validatable<SrqConfig> {
  mapping::MappingOptions mapping;            ///< `mapping:` (preprocess, octomap, visibility)
  risk::RiskOptions risk;                     ///< `risk:`
  planning::SpeedLimitOptions speed_limits;   ///< `planning.speed_limits:`
  planning::PlannerOptions planner;           ///< `planning.optimizer:`
  risk::RegistrationOptions registration;     ///< `registration:` (misregistered frames)
  MethodLimits particles = kParticlesLimits;  ///< `methods.particles:`
  MethodLimits set_based = kSetBasedLimits;   ///< `methods.set-based:`
  /// Where the values came from ("<defaults>" or the file path), for logs and summaries.
  std::string source = "<defaults>";

  /// Every part valid: else the first field out of its documented range, named with its section
  /// ("risk.t_pred_s").
  std::optional<FieldError> Validate() const;

  /// The configuration one risk method runs with: speed_limits' vehicle and pedestrian laws
  /// replaced by the method's MethodLimits (srq: unchanged).
  SrqConfig forMethod(risk::RiskMethod method) const;
};

/// The built-in defaults of every module (what an empty srq.yaml gives).
SrqConfig defaultConfig();

/// Reads a config file. Absent keys keep their defaults; unknown keys at any level (the top level
/// accepts exactly mapping, risk, planning, registration, methods) are rejected.
/// @throws ParseError if the file cannot be read or is not YAML; ConfigError naming the file and
///         key path for an unknown key, a wrong type or an invalid value.
SrqConfig loadConfig(const std::string& path);

/// The same from YAML text (`name` is used in messages).
SrqConfig loadConfigFromString(const std::string& yaml_text, const std::string& name);

}  // namespace srq::services
