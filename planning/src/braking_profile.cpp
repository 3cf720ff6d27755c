// Time-optimal braking with bounded jerk and deceleration (bang-bang; the standard S-curve stop).
#include "braking_profile.hpp"

#include <algorithm>
#include <cmath>

namespace srq::planning::detail {
namespace {

PlannerState advance(const PlannerState& x, double j, double t) {
  return PlannerState{x.s_m + x.v_mps * t + x.a_mps2 * t * t / 2.0 + j * t * t * t / 6.0,
                      x.v_mps + x.a_mps2 * t + j * t * t / 2.0, x.a_mps2 + j * t};
}

/// Smallest t in (0, duration] with v(t) = 0 while v decreases, or -1.
double firstStop(const PlannerState& x, double j, double duration) {
  // v(t) = v + a t + j t^2 / 2; find the first root in (0, duration].
  const double v = x.v_mps;
  const double a = x.a_mps2;
  if (v <= 0.0) {
    return 0.0;
  }
  auto vel = [&](double t) { return v + a * t + j * t * t / 2.0; };
  // v is a parabola: its minimum over [0, duration] is at an end or at t = -a / j.
  double t_min = duration;
  if (j > 0.0) {
    t_min = std::clamp(-a / j, 0.0, duration);
  }
  if (vel(t_min) > 0.0 && vel(duration) > 0.0) {
    return -1.0;
  }
  double hi = vel(t_min) <= 0.0 ? t_min : duration;
  double lo = 0.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (vel(mid) > 0.0 ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

PiecewiseJerkMotion::PiecewiseJerkMotion(const PlannerState& start, std::vector<Segment> segments) {
  PlannerState x = start;
  double t = 0.0;
  bool stopped = x.v_mps <= 0.0;
  for (const Segment& seg : segments) {
    if (stopped || !(seg.duration_s > 0.0)) {
      continue;
    }
    double d = seg.duration_s;
    const double t_stop = firstStop(x, seg.jerk_mps3, d);
    if (t_stop >= 0.0) {
      d = t_stop;
      stopped = true;
    }
    knots_.push_back(Knot{t, x, seg.jerk_mps3, d});
    x = advance(x, seg.jerk_mps3, d);
    t += d;
  }
  // Standstill: the brakes hold, so a drops to 0 (the one kinematic jump of the profile).
  rest_ = PlannerState{x.s_m, 0.0, 0.0};
  rest_t_s_ = t;
}

PlannerState PiecewiseJerkMotion::at(double t_s) const {
  if (t_s >= rest_t_s_) {
    return rest_;
  }
  for (const Knot& k : knots_) {
    if (t_s < k.t_s + k.duration_s) {
      return advance(k.x, k.jerk_mps3, std::max(0.0, t_s - k.t_s));
    }
  }
  return rest_;
}

PiecewiseJerkMotion maxBraking(const PlannerState& start, const PlannerOptions& o) {
  using Segment = PiecewiseJerkMotion::Segment;
  const double J = o.j_max_mps3;   // > 0: easing off
  const double Jm = o.j_min_mps3;  // < 0: braking in
  const double amin = o.a_min_mps2;
  // Speed still lost when easing off from a < 0 to 0 at J: a^2 / (2 J). Braking must switch to
  // easing off when the remaining speed equals it (sigma = 0).
  auto sigma = [&](const PlannerState& x) {
    return x.a_mps2 < 0.0 ? x.v_mps - x.a_mps2 * x.a_mps2 / (2.0 * J) : x.v_mps;
  };
  std::vector<Segment> segs;
  PlannerState x = start;
  if (x.v_mps <= 0.0) {
    return {start, {}};
  }
  bool hold = true;
  if (x.a_mps2 > amin) {
    const double t_a = (x.a_mps2 - amin) / -Jm;
    const PlannerState end = advance(x, Jm, t_a);
    if (sigma(end) > 0.0) {
      segs.push_back({t_a, Jm});
      x = end;
    } else if (sigma(x) <= 0.0) {
      hold = false;  // already on (or below) the easing-off curve
    } else {
      double lo = 0.0;
      double hi = t_a;
      for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        (sigma(advance(x, Jm, mid)) > 0.0 ? lo : hi) = mid;
      }
      segs.push_back({lo, Jm});
      x = advance(x, Jm, lo);
      hold = false;
    }
  } else if (x.a_mps2 < amin) {
    // Braking harder than the bound: ease off to a_min (sigma is constant on this arc).
    if (sigma(x) <= 0.0) {
      hold = false;
    } else {
      const double t_a = (amin - x.a_mps2) / J;
      segs.push_back({t_a, J});
      x = advance(x, J, t_a);
    }
  }
  if (hold && amin < 0.0) {
    const double t_b = std::max(0.0, sigma(x) / -amin);
    segs.push_back({t_b, 0.0});
    x = advance(x, 0.0, t_b);
  }
  if (x.a_mps2 < 0.0) {
    segs.push_back({-x.a_mps2 / J, J});
  }
  // After easing off, v and a are 0 up to rounding: standstill follows.
  return {start, segs};
}

}  // namespace srq::planning::detail
