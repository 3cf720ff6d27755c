#include "srq/services/dds/convert_planning.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "srq/base/errors.hpp"
#include "srq/services/dds/convert.hpp"

namespace srq::dds {
namespace {

[[noreturn]] void invalid(const std::string& field, const std::string& what) {
  throw ValidationError(field + ": " + what);
}

std::string str(const char* s) { return s != nullptr ? std::string(s) : std::string(); }

template <typename Seq>
std::vector<double> toVector(const Seq& seq) {
  return std::vector<double>(seq._buffer, seq._buffer + seq._length);
}

}  // namespace

SpeedLimitsMessage toSpeedLimits(const planning::SpeedLimitProfile& limits, double ego_s_m,
                                 const HeaderValue& header) {
  if (limits.s_m.size() != limits.base_limit_mps.size()) {
    throw InvalidArgument("toSpeedLimits: " + std::to_string(limits.s_m.size()) + " samples but " +
                          std::to_string(limits.base_limit_mps.size()) + " base limits");
  }
  SpeedLimitsMessage m;
  m.header = header;
  m.ego_s_m = ego_s_m;
  m.stop_decel_mps2 = limits.stop_decel_mps2;
  m.stop_margin_m = limits.stop_margin_m;
  // One "road" entry per base sample, [s_i, s_i+1]: the planner's speed envelope is built on
  // the sample grid itself, so the grid must cross DDS unchanged (merging equal runs would keep
  // vLimitAt() but change the plan).
  for (std::size_t i = 0; i < limits.s_m.size(); ++i) {
    const double s_end = i + 1 < limits.s_m.size() ? limits.s_m[i + 1] : limits.s_m[i];
    m.limits.push_back({limits.s_m[i], s_end, limits.base_limit_mps[i], kLimitRoad, 0.0});
  }
  for (const planning::RiskCluster& c : limits.clusters) {
    if (c.hasLimit()) {
      m.limits.push_back(
          {c.apply_begin_m, c.apply_end_m, c.v_limit_mps, kLimitOcclusion, c.total_risk});
    }
  }
  if (limits.stop_s_m) {
    m.limits.push_back({*limits.stop_s_m, *limits.stop_s_m, 0.0, kLimitStop, 0.0});
  }
  return m;
}

StampedLimits fromSpeedLimits(const msg::SpeedLimits& m) {
  StampedLimits out;
  out.header.stamp_s = validateStamp(m.header.stamp, "SpeedLimits.header");
  out.header.frame_id = str(m.header.frame_id);
  if (!std::isfinite(m.ego_s_m)) {
    invalid("SpeedLimits.ego_s_m", "is not finite");
  }
  out.ego_s_m = m.ego_s_m;
  planning::SpeedLimitProfile& p = out.limits;
  p.stop_decel_mps2 = m.stop_decel_mps2;
  p.stop_margin_m = m.stop_margin_m;
  double last_road_start = -std::numeric_limits<double>::infinity();
  for (std::uint32_t k = 0; k < m.limits._length; ++k) {
    const msg::SpeedLimit& e = m.limits._buffer[k];
    const std::string where = "SpeedLimits.limits[" + std::to_string(k) + "]";
    if (!std::isfinite(e.s_start_m) || !std::isfinite(e.s_end_m)) {
      invalid(where + ".s_start_m/s_end_m", "is not finite");
    }
    if (e.s_end_m < e.s_start_m) {
      invalid(where + ".s_end_m",
              std::to_string(e.s_end_m) + " is before s_start_m " + std::to_string(e.s_start_m));
    }
    if (!std::isfinite(e.v_max_mps) || e.v_max_mps < 0.0) {
      invalid(where + ".v_max_mps", std::to_string(e.v_max_mps) + " is not a finite value >= 0");
    }
    if (!std::isfinite(e.risk) || e.risk < 0.0) {
      invalid(where + ".risk", "is not a finite value >= 0");
    }
    const std::string reason = str(e.reason);
    if (reason == kLimitRoad) {
      if (!(e.s_start_m > last_road_start)) {
        invalid(where + ".s_start_m", "road samples must be strictly increasing in s");
      }
      last_road_start = e.s_start_m;
      p.s_m.push_back(e.s_start_m);
      p.base_limit_mps.push_back(e.v_max_mps);
    } else if (reason == kLimitOcclusion) {
      planning::RiskCluster c;
      c.s_begin_m = e.s_start_m;
      c.s_end_m = e.s_end_m;
      c.apply_begin_m = e.s_start_m;
      c.apply_end_m = e.s_end_m;
      c.weighted_s_m = 0.5 * (e.s_start_m + e.s_end_m);  // not transmitted; informative only
      c.total_risk = e.risk;
      c.v_limit_mps = e.v_max_mps;
      p.clusters.push_back(c);
    } else if (reason == kLimitStop) {
      if (p.stop_s_m) {
        invalid(where + ".reason", "a second 'stop' entry");
      }
      p.stop_s_m = e.s_start_m;
    } else {
      invalid(where + ".reason", "'" + reason + "' is not road, occlusion or stop");
    }
  }
  if (p.s_m.empty()) {
    invalid("SpeedLimits.limits", "has no 'road' entry");
  }
  if (p.stop_s_m && !(std::isfinite(m.stop_decel_mps2) && m.stop_decel_mps2 > 0.0)) {
    invalid("SpeedLimits.stop_decel_mps2", "must be a finite value > 0 with a stop entry");
  }
  if (p.stop_s_m && !(std::isfinite(m.stop_margin_m) && m.stop_margin_m >= 0.0)) {
    invalid("SpeedLimits.stop_margin_m", "must be a finite value >= 0 with a stop entry");
  }
  p.v_limit_mps.resize(p.s_m.size());
  for (std::size_t i = 0; i < p.s_m.size(); ++i) {
    p.v_limit_mps[i] = p.vLimitAt(p.s_m[i]);
  }
  return out;
}

SpeedProfileMessage toSpeedProfile(const planning::SpeedProfile& profile,
                                   const HeaderValue& header) {
  SpeedProfileMessage m;
  m.header = header;
  m.t_s = profile.t_s;
  m.s_m = profile.s_m;
  m.v_mps = profile.v_mps;
  m.a_mps2 = profile.a_mps2;
  m.j_mps3 = profile.j_mps3;
  m.termination = profile.summary.termination;
  m.iterations = profile.summary.iterations;
  m.final_cost = profile.summary.final_cost;
  m.max_violation_mps = profile.summary.max_limit_violation_mps;
  m.usable = profile.summary.usable;
  m.status = planning::toString(profile.summary.status);
  return m;
}

planning::SpeedProfile fromSpeedProfile(const msg::SpeedProfile& m) {
  validateStamp(m.header.stamp, "SpeedProfile.header");
  planning::SpeedProfile p;
  p.t_s = toVector(m.t_s);
  p.s_m = toVector(m.s_m);
  p.v_mps = toVector(m.v_mps);
  p.a_mps2 = toVector(m.a_mps2);
  p.j_mps3 = toVector(m.j_mps3);
  const std::size_t n = p.t_s.size();
  const std::array<std::pair<const char*, const std::vector<double>*>, 5> arrays = {
      {{"t_s", &p.t_s},
       {"s_m", &p.s_m},
       {"v_mps", &p.v_mps},
       {"a_mps2", &p.a_mps2},
       {"j_mps3", &p.j_mps3}}};
  for (const auto& [name, values] : arrays) {
    if (values->size() != n) {
      invalid(std::string("SpeedProfile.") + name,
              "has " + std::to_string(values->size()) + " values, t_s has " + std::to_string(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite((*values)[i])) {
        invalid(std::string("SpeedProfile.") + name + "[" + std::to_string(i) + "]",
                "is not finite");
      }
    }
  }
  const std::string status = str(m.status);
  bool known = false;
  for (planning::PlanStatus s : {planning::PlanStatus::kOk, planning::PlanStatus::kInfeasibleStart,
                                 planning::PlanStatus::kSolverFailure}) {
    if (status == planning::toString(s)) {
      p.summary.status = s;
      known = true;
    }
  }
  if (!known) {
    invalid("SpeedProfile.status", "'" + status + "' is not a planner status");
  }
  p.summary.termination = str(m.termination);
  p.summary.iterations = m.iterations;
  p.summary.final_cost = m.final_cost;
  p.summary.max_limit_violation_mps = m.max_violation_mps;
  p.summary.usable = m.usable;
  return p;
}

}  // namespace srq::dds
