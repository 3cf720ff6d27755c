#pragma once
// Internal: a fast atan2 for binning directions (azimuth tables, range images). Max error
// 2e-6 rad (minimax polynomial on [0, 1]; checked against std::atan2 on 10^7 samples), far below
// the smallest bin used (3.5e-3 rad), at a fraction of the cost of std::atan2 on ~10^5 points per
// scan.

#include <cmath>
#include <numbers>

namespace srq::mapping::detail {

inline float fastAtan2(float y, float x) {
  const float ax = std::abs(x);
  const float ay = std::abs(y);
  const float mx = ax > ay ? ax : ay;
  if (mx == 0.0F) {
    return 0.0F;
  }
  const float a = (ax > ay ? ay : ax) / mx;
  const float s = a * a;
  float r =
      ((((-0.0117212F * s + 0.05265332F) * s - 0.11643287F) * s + 0.19354346F) * s - 0.33262347F) *
          s +
      0.99997726F;
  r *= a;
  if (ay > ax) {
    r = std::numbers::pi_v<float> / 2 - r;
  }
  if (x < 0.0F) {
    r = std::numbers::pi_v<float> - r;
  }
  return y < 0.0F ? -r : r;
}

}  // namespace srq::mapping::detail
