// Discomfort score of the paper's Evaluation (Metrics), from Yu et al. 2019.
#include "srq/planning/discomfort.hpp"

#include <cmath>
#include <sstream>

#include "srq/base/errors.hpp"

namespace srq::planning {
namespace {

/// Integral over [0, h] of max(0, f) for f linear from f0 to f1.
double positivePart(double f0, double f1, double h) {
  if (f0 >= 0.0 && f1 >= 0.0) {
    return 0.5 * (f0 + f1) * h;
  }
  if (f0 <= 0.0 && f1 <= 0.0) {
    return 0.0;
  }
  // One sign change: the positive triangle.
  const double fp = f0 > 0.0 ? f0 : f1;
  const double fn = f0 > 0.0 ? f1 : f0;
  const double h_pos = h * fp / (fp - fn);
  return 0.5 * fp * h_pos;
}

}  // namespace

double discomfortScore(const std::vector<double>& t_s, const std::vector<double>& a_mps2,
                       double a_th_mps2) {
  if (t_s.size() != a_mps2.size()) {
    std::ostringstream msg;
    msg << "discomfortScore: " << t_s.size() << " times but " << a_mps2.size() << " accelerations";
    throw InvalidArgument(msg.str());
  }
  if (!std::isfinite(a_th_mps2) || a_th_mps2 < 0.0) {
    throw InvalidArgument("discomfortScore: a_th_mps2 must be finite and >= 0");
  }
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (!std::isfinite(t_s[i]) || !std::isfinite(a_mps2[i])) {
      std::ostringstream msg;
      msg << "discomfortScore: sample " << i << " is not finite";
      throw InvalidArgument(msg.str());
    }
    if (i > 0 && !(t_s[i] > t_s[i - 1])) {
      std::ostringstream msg;
      msg << "discomfortScore: t_s[" << i << "] = " << t_s[i] << " is not after t_s[" << i - 1
          << "] = " << t_s[i - 1];
      throw InvalidArgument(msg.str());
    }
  }
  if (t_s.size() < 2) {
    return 0.0;
  }
  double integral = 0.0;
  for (std::size_t i = 0; i + 1 < t_s.size(); ++i) {
    double t0 = t_s[i];
    const double t1 = t_s[i + 1];
    double a0 = a_mps2[i];
    const double a1 = a_mps2[i + 1];
    // |a| is linear on each side of a zero crossing of a: split there.
    if ((a0 < 0.0 && a1 > 0.0) || (a0 > 0.0 && a1 < 0.0)) {
      const double tz = t0 + (t1 - t0) * a0 / (a0 - a1);
      integral += positivePart(std::abs(a0) - a_th_mps2, -a_th_mps2, tz - t0);
      t0 = tz;
      a0 = 0.0;
    }
    integral += positivePart(std::abs(a0) - a_th_mps2, std::abs(a1) - a_th_mps2, t1 - t0);
  }
  return integral / (t_s.back() - t_s.front());
}

}  // namespace srq::planning
