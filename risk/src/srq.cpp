#include "srq/risk/srq.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "srq/base/errors.hpp"

namespace srq::risk {
namespace {

void checkDomain(double s_start_m, double s_end_m, double v_max_mps, double t_pred_s) {
  if (!(s_end_m >= s_start_m) || !(v_max_mps >= 0.0) || !(t_pred_s > 0.0) ||
      !std::isfinite(s_start_m) || !std::isfinite(s_end_m) || !std::isfinite(v_max_mps) ||
      !std::isfinite(t_pred_s)) {
    throw InvalidArgument("srqG: need s_end >= s_start, v_max >= 0, t_pred > 0 (got s_s=" +
                          std::to_string(s_start_m) + ", s_e=" + std::to_string(s_end_m) +
                          ", v_max=" + std::to_string(v_max_mps) +
                          ", t_pred=" + std::to_string(t_pred_s) + ")");
  }
}

}  // namespace

double srqG(double s_m, double s_start_m, double s_end_m, double v_max_mps, double t_pred_s) {
  checkDomain(s_start_m, s_end_m, v_max_mps, t_pred_s);
  // Paper IV-C, general closed form: integrate the measure of speeds v in [(s-x)/T, v_max] that
  // take a phantom from x to s within T, over x in [max(s_s, s - v_max T), min(s_e, s)].
  const double reach_m = v_max_mps * t_pred_s;
  const double x_lo = std::max(s_start_m, s_m - reach_m);
  const double x_hi = std::min(s_end_m, s_m);
  if (!(x_hi > x_lo)) {
    return 0.0;
  }
  // With u = s - x the integrand is v_max - u / T over u in [s - x_hi, s - x_lo].
  const double u0 = s_m - x_hi;
  const double u1 = s_m - x_lo;
  const double g = v_max_mps * (u1 - u0) - (u1 * u1 - u0 * u0) / (2.0 * t_pred_s);
  return std::max(0.0, g);
}

double srqGPaper(double s_m, double s_start_m, double s_end_m, double v_max_mps, double t_pred_s) {
  checkDomain(s_start_m, s_end_m, v_max_mps, t_pred_s);
  const double reach_m = v_max_mps * t_pred_s;
  if (s_end_m - s_start_m > reach_m) {
    throw InvalidArgument("srqGPaper: the three-piece formula needs s_e - s_s <= v_max T");
  }
  const double t = t_pred_s;
  const double v = v_max_mps;
  // Paper eq. g: I1 = [s_s, s_e], I2 = [s_e, s_s + v T], I3 = [s_s + v T, s_e + v T].
  if (s_m < s_start_m || s_m > s_end_m + reach_m) {
    return 0.0;
  }
  if (s_m <= s_end_m) {
    return 0.5 * (2.0 * v - (s_m - s_start_m) / t) * (s_m - s_start_m);
  }
  if (s_m <= s_start_m + reach_m) {
    return 0.5 * (2.0 * v - (s_m - s_start_m) / t - (s_m - s_end_m) / t) * (s_end_m - s_start_m);
  }
  return 0.5 * (v - (s_m - s_end_m) / t) * (s_end_m - (s_m - reach_m));
}

double srqO(double s_m, double s_start_m, double s_end_m, double v_max_mps, double t_pred_s) {
  // Paper eq. o: a longer PVS is more likely to hold a real vehicle.
  return (s_end_m - s_start_m) * srqG(s_m, s_start_m, s_end_m, v_max_mps, t_pred_s);
}

double normalQuantile(double p) {
  if (!(p > 0.0 && p < 1.0)) {
    throw InvalidArgument("normalQuantile: p must be in (0, 1), got " + std::to_string(p));
  }
  // Newton iterations on Phi(z) = p from a logistic start; Phi via erfc is exact to double
  // precision, so a few steps give the quantile to ~1e-15.
  double z = std::log(p / (1.0 - p)) / 1.702;
  for (int i = 0; i < 50; ++i) {
    const double cdf = 0.5 * std::erfc(-z / std::numbers::sqrt2);
    const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
    if (pdf <= 0.0) {
      break;
    }
    const double step = (cdf - p) / pdf;
    z -= step;
    if (std::abs(step) < 1e-14) {
      break;
    }
  }
  return z;
}

double lateralSigma(double lane_width_m, double confidence) {
  if (!(lane_width_m > 0.0) || !(confidence > 0.0 && confidence < 1.0)) {
    throw InvalidArgument("lateralSigma: need lane width > 0 and confidence in (0, 1)");
  }
  // Paper IV-D: the confidence interval [-w/2, w/2] holds `confidence` of the mass.
  return (0.5 * lane_width_m) / normalQuantile(1.0 - 0.5 * (1.0 - confidence));
}

double lateralWeight(double d_m, double lane_width_m, double confidence) {
  const double sigma = lateralSigma(lane_width_m, confidence);
  const double z = d_m / sigma;
  return std::exp(-0.5 * z * z) / (sigma * std::sqrt(2.0 * std::numbers::pi));
}

}  // namespace srq::risk
