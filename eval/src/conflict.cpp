#include "srq/eval/conflict.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "srq/eval/shapes.hpp"

namespace srq::eval {
namespace {
OrientedBox boxOn(const Polyline& path, double u, const BoxSize& size) {
  OrientedBox b;
  b.center_m = path.pointAt(u);
  b.yaw_rad = path.headingAt(u);
  b.length_m = size.length_m;
  b.width_m = size.width_m;
  return b;
}
}  // namespace

std::optional<ConflictZone> computeConflictZone(const Route& route, const BoxSize& ego,
                                                double start_s_m, const Polyline& agent_path,
                                                const BoxSize& agent, double step_m,
                                                double max_length_m) {
  const Polyline& rp = route.path();
  const int nu = static_cast<int>(std::floor(agent_path.length_m() / step_m)) + 1;
  std::vector<OrientedBox> agent_boxes;
  agent_boxes.reserve(static_cast<std::size_t>(nu));
  for (int i = 0; i < nu; ++i) {
    agent_boxes.push_back(boxOn(agent_path, i * step_m, agent));
  }
  const double reach =
      0.5 * std::hypot(ego.length_m, ego.width_m) + 0.5 * std::hypot(agent.length_m, agent.width_m);
  std::optional<ConflictZone> zone;
  double u_lo = std::numeric_limits<double>::infinity();
  double u_hi = -u_lo;
  // Overlap of the ego box at s with any agent box; widens [u_lo, u_hi] when asked to.
  auto overlapsAt = [&](double s, bool record) {
    const OrientedBox eb = boxOn(rp, s, ego);
    bool any = false;
    for (int i = 0; i < nu; ++i) {
      if ((agent_boxes[static_cast<std::size_t>(i)].center_m - eb.center_m).norm() > reach) {
        continue;
      }
      if (boxesOverlap(eb, agent_boxes[static_cast<std::size_t>(i)])) {
        any = true;
        if (!record) {
          return true;
        }
        u_lo = std::min(u_lo, i * step_m);
        u_hi = std::max(u_hi, i * step_m);
      }
    }
    return any;
  };
  const double s_first = std::max(0.0, start_s_m);
  for (double s = s_first; s <= rp.length_m(); s += step_m) {
    const bool any = overlapsAt(s, true);
    if (any) {
      if (!zone) {
        // The entry matters to the centimetre (the reactive layer stops the ego just before it):
        // bisect between the last free sample and this one.
        double lo = std::max(s_first, s - step_m);
        double hi = s;
        if (lo < hi && !overlapsAt(lo, false)) {
          while (hi - lo > 1e-3) {
            const double mid = 0.5 * (lo + hi);
            (overlapsAt(mid, false) ? hi : lo) = mid;
          }
        }
        zone = ConflictZone{hi, s, 0.0, 0.0};
      }
      zone->s_out_m = s;
      if (s - zone->s_in_m >= max_length_m) {
        break;
      }
    } else if (zone) {
      break;  // end of the first region
    }
  }
  if (zone) {
    zone->u_in_m = u_lo;
    zone->u_out_m = u_hi;
  }
  return zone;
}

double releaseArcLength(const ConflictZone& zone, double ego_time_to_mid_s, double agent_speed_mps,
                        double meet_offset_s) {
  const double t_meet = std::max(0.0, ego_time_to_mid_s + meet_offset_s);
  return std::clamp(zone.uMid_m() - agent_speed_mps * t_meet, 0.0, zone.uMid_m());
}

double timeToCover(const std::vector<double>& t_s, const std::vector<double>& v_mps,
                   double t_from_s, double distance_m, double min_speed_mps) {
  if (distance_m <= 0.0) {
    return 0.0;
  }
  double covered = 0.0;
  double t_prev = t_from_s;
  double v_prev = v_mps.empty() ? 0.0 : v_mps.front();
  // Speed at t_from_s.
  for (std::size_t k = 0; k + 1 < t_s.size(); ++k) {
    if (t_s[k + 1] <= t_from_s) {
      continue;
    }
    const double ta = std::max(t_s[k], t_from_s);
    const double w = (ta - t_s[k]) / (t_s[k + 1] - t_s[k]);
    const double va = v_mps[k] + w * (v_mps[k + 1] - v_mps[k]);
    const double vb = v_mps[k + 1];
    const double dt = t_s[k + 1] - ta;
    const double seg = 0.5 * (va + vb) * dt;
    if (covered + seg >= distance_m) {
      // Solve inside the segment with linear speed: covered + va tau + (vb-va)/(2 dt) tau^2.
      const double need = distance_m - covered;
      const double acc = (vb - va) / dt;
      double tau = 0.0;
      if (std::abs(acc) < 1e-12) {
        tau = need / std::max(va, 1e-9);
      } else {
        const double disc = std::max(0.0, va * va + 2.0 * acc * need);
        tau = (-va + std::sqrt(disc)) / acc;
      }
      return ta - t_from_s + std::clamp(tau, 0.0, dt);
    }
    covered += seg;
    t_prev = t_s[k + 1];
    v_prev = vb;
  }
  return t_prev - t_from_s + (distance_m - covered) / std::max(v_prev, min_speed_mps);
}

}  // namespace srq::eval
