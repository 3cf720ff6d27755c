#include "srq/eval/eval_config.hpp"

#include "srq/base/errors.hpp"
#include "srq/services/config_mapping.hpp"
#include "srq/services/config_planning.hpp"
#include "srq/services/config_risk.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::eval {
namespace {

/// Reads the section `key` of `root` into `opts` with read(section, opts), then rejects unknown
/// keys and out-of-range values ("<file>: <field> <message>").
template <typename T>
void readSection(config::Section& root, const char* key, T& opts,
                 void (*read)(config::Section&, T&)) {
  config::Section sec = root.child(key);
  read(sec, opts);
  sec.finish();
  std::string why;
  if (!opts.IsValid(&why)) {
    throw ConfigError(sec.file() + ": " + why);
  }
}

void readSim(config::Section& s, SimOptions& o) {
  SRQ_SECTION_GET(s, o, step_s, replan_period_s, min_timing_speed_mps);
}

void readEgo(config::Section& s, EgoLimits& o) {
  SRQ_SECTION_GET(s, o, max_accel_mps2, emergency_decel_mps2, tracking_jerk_mps3,
                  emergency_jerk_mps3, speed_gain_per_s);
}

void readReactive(config::Section& s, ReactiveOptions& o) {
  SRQ_SECTION_GET(s, o, delay_s, time_margin_s, stop_margin_m);
}

void readSensing(config::Section& s, SensingOptions& o) {
  if (s.has("mode")) {
    const auto m = s.require<std::string>("mode");
    if (m == "fast") {
      o.mode = SensingMode::kFast;
    } else if (m == "lidar") {
      o.mode = SensingMode::kLidar;
    } else {
      s.fail("mode", "must be fast or lidar");
    }
  }
  SRQ_SECTION_GET(s, o, grid_size_m, resolution_m, range_m, min_block_height_m);
  config::Section l = s.child("lidar");
  SRQ_SECTION_GET(l, o.lidar, channels, min_elevation_deg, max_elevation_deg, azimuth_step_deg,
                  max_range_m, min_hits_to_detect);
  l.finish();
}

void readMethodSections(config::Section& sec, MethodOptions& m) {
  {
    config::Section r = sec.child("risk");
    config::readRiskOptions(r, m.risk);
  }
  {
    config::Section p = sec.child("planning");
    config::readPlanningOptions(p, m.limits, m.planner);
  }
}

}  // namespace

EvalConfig readEvalConfig(config::Section& root) {
  EvalConfig cfg;
  cfg.source = root.file();
  readSection(root, "sim", cfg.eval.sim, readSim);
  readSection(root, "ego", cfg.eval.ego, readEgo);
  readSection(root, "reactive", cfg.eval.reactive, readReactive);
  readSection(root, "sensing", cfg.eval.sensing, readSensing);
  {
    config::Section s = root.child("mapping");
    config::readMappingOptions(s, cfg.mapping);
  }
  // Shared risk and planning sections, then each method's overrides on a copy.
  MethodOptions shared;
  readMethodSections(root, shared);
  config::Section methods = root.child("methods");
  for (Method m : allMethods()) {
    cfg.method(m) = shared;
    config::Section ms = methods.child(std::string(toString(m)));
    readMethodSections(ms, cfg.method(m));
    ms.finish();
  }
  {
    // proposed-memory: proposed (its thresholds included) with the occlusion memory on.
    MethodOptions& pm = cfg.method(Method::kProposedMemory);
    pm = cfg.method(Method::kProposed);
    pm.risk.memory.enabled = true;
    config::Section ms = methods.child(std::string(toString(Method::kProposedMemory)));
    readMethodSections(ms, pm);
    ms.finish();
  }
  methods.finish();
  root.finish();
  return cfg;
}

EvalConfig loadEvalConfig(const std::string& file) {
  config::Section root = config::Section::fromFile(file);
  return readEvalConfig(root);
}

}  // namespace srq::eval
