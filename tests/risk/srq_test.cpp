// SRQ g(s), o(s) and the lateral density w(d) (paper IV-C, IV-D).
#include "srq/risk/srq.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "srq/base/errors.hpp"

namespace srq::risk {
namespace {

constexpr double kV = 12.5;  // [m/s]
constexpr double kT = 3.0;   // [s]

double integrate(double (*f)(double, double, double, double, double), double a, double b,
                 double s_s, double s_e, double v, double t, int n = 20000) {
  // Simpson's rule.
  const double h = (b - a) / n;
  double sum = f(a, s_s, s_e, v, t) + f(b, s_s, s_e, v, t);
  for (int i = 1; i < n; ++i) {
    sum += (i % 2 == 1 ? 4.0 : 2.0) * f(a + i * h, s_s, s_e, v, t);
  }
  return sum * h / 3.0;
}

TEST(SrqG, EqualsThePapersThreePieceFormulaWhenThePvsIsShort) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const double s_s = -20.0 + 40.0 * u(rng);
    const double len = kV * kT * u(rng);  // s_e - s_s <= v_max T
    const double s_e = s_s + len;
    const double s = s_s - 5.0 + (len + kV * kT + 10.0) * u(rng);
    EXPECT_NEAR(srqG(s, s_s, s_e, kV, kT), srqGPaper(s, s_s, s_e, kV, kT), 1e-9)
        << "s=" << s << " s_s=" << s_s << " s_e=" << s_e;
  }
}

TEST(SrqG, HandComputedValues) {
  // s_s = 0, s_e = 10, v T = 37.5. I1 at s = 4: (2v - 4/T) * 4 / 2 = (25 - 4/3) * 2.
  EXPECT_NEAR(srqG(4.0, 0.0, 10.0, kV, kT), (25.0 - 4.0 / 3.0) * 2.0, 1e-12);
  // I2 at s = 20: (2v - 20/T - 10/T) * 10 / 2 = (25 - 10) * 5 = 75.
  EXPECT_NEAR(srqG(20.0, 0.0, 10.0, kV, kT), 75.0, 1e-12);
  // I3 at s = 40: (v - 30/T) (10 - 2.5) / 2 = 2.5 * 7.5 / 2.
  EXPECT_NEAR(srqG(40.0, 0.0, 10.0, kV, kT), 2.5 * 7.5 / 2.0, 1e-12);
}

TEST(SrqG, ContinuousAtTheIntervalEnds) {
  for (double len : {5.0, 20.0, 37.5, 60.0}) {  // also longer than v_max T
    const double s_s = 3.0;
    const double s_e = s_s + len;
    for (double at : {s_s, s_e, s_s + kV * kT, s_e + kV * kT}) {
      const double eps = 1e-7;
      EXPECT_NEAR(srqG(at - eps, s_s, s_e, kV, kT), srqG(at + eps, s_s, s_e, kV, kT), 1e-5)
          << "len=" << len << " at=" << at;
    }
  }
}

TEST(SrqG, ZeroOutsideItsSupport) {
  const double s_s = 2.0;
  const double s_e = 12.0;
  EXPECT_EQ(srqG(s_s - 1e-9, s_s, s_e, kV, kT), 0.0);
  EXPECT_EQ(srqG(s_s - 50.0, s_s, s_e, kV, kT), 0.0);
  EXPECT_EQ(srqG(s_e + kV * kT + 1e-9, s_s, s_e, kV, kT), 0.0);
  EXPECT_EQ(srqG(s_e + kV * kT + 100.0, s_s, s_e, kV, kT), 0.0);
  EXPECT_GT(srqG(s_s + 1e-3, s_s, s_e, kV, kT), 0.0);
  EXPECT_GT(srqG(s_e + kV * kT - 1e-3, s_s, s_e, kV, kT), 0.0);
}

TEST(SrqG, IntegralIsLengthTimesVmaxSquaredTimesTOverTwo) {
  for (double len : {1.0, 10.0, 37.5, 80.0}) {
    const double s_s = -4.0;
    const double s_e = s_s + len;
    const double integral = integrate(&srqG, s_s, s_e + kV * kT, s_s, s_e, kV, kT);
    EXPECT_NEAR(integral, len * kV * kV * kT / 2.0, 1e-6 * len * kV * kV * kT) << "len=" << len;
  }
}

TEST(SrqG, GeneralFormPlateausForAPvsLongerThanVmaxT) {
  // For s in [s_s + v T, s_e] every x in [s - v T, s] contributes: g = v^2 T / 2.
  const double s_s = 0.0;
  const double s_e = 100.0;
  EXPECT_NEAR(srqG(60.0, s_s, s_e, kV, kT), kV * kV * kT / 2.0, 1e-9);
  EXPECT_THROW(srqGPaper(60.0, s_s, s_e, kV, kT), InvalidArgument);
}

TEST(SrqG, AgreesWithMonteCarloWithinOnePercentOfThePeak) {
  // Phantom initial states (x, v) uniform on [s_s, s_e] x [0, v_max]; g(s) = measure of the
  // states that reach s within T = (s_e - s_s) v_max * P(x <= s <= x + v T).
  const double s_s = 5.0;
  const double s_e = 25.0;
  const int n = 200000;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ux(s_s, s_e);
  std::uniform_real_distribution<double> uv(0.0, kV);
  std::vector<double> xs(n);
  std::vector<double> ends(n);
  for (int i = 0; i < n; ++i) {
    xs[i] = ux(rng);
    ends[i] = xs[i] + uv(rng) * kT;
  }
  double peak = 0.0;
  std::vector<double> s_values;
  for (double s = s_s - 2.0; s <= s_e + kV * kT + 2.0; s += 0.5) {
    s_values.push_back(s);
    peak = std::max(peak, srqG(s, s_s, s_e, kV, kT));
  }
  for (double s : s_values) {
    int hits = 0;
    for (int i = 0; i < n; ++i) {
      hits += (xs[i] <= s && s <= ends[i]) ? 1 : 0;
    }
    const double mc = (s_e - s_s) * kV * hits / n;
    EXPECT_NEAR(mc, srqG(s, s_s, s_e, kV, kT), 0.01 * peak) << "s=" << s;
  }
}

TEST(SrqO, IsLengthTimesG) {
  EXPECT_NEAR(srqO(20.0, 0.0, 10.0, kV, kT), 10.0 * 75.0, 1e-9);
  EXPECT_EQ(srqO(5.0, 5.0, 5.0, kV, kT), 0.0);  // an empty PVS carries no risk
}

TEST(SrqG, RejectsArgumentsOutsideItsDomain) {
  EXPECT_THROW(srqG(0.0, 10.0, 5.0, kV, kT), InvalidArgument);
  EXPECT_THROW(srqG(0.0, 0.0, 5.0, -1.0, kT), InvalidArgument);
  EXPECT_THROW(srqG(0.0, 0.0, 5.0, kV, 0.0), InvalidArgument);
  EXPECT_THROW(srqG(0.0, 0.0, std::nan(""), kV, kT), InvalidArgument);
}

TEST(LateralWeight, NinetyPercentOfTheMassLiesWithinTheLane) {
  for (double width : {2.5, 3.5, 4.2}) {
    const auto w = [](double d, double, double, double lw, double) { return lateralWeight(d, lw); };
    const auto f = +w;
    // integrate() passes (s, s_s, s_e, v, t); reuse it with the width in the v slot.
    EXPECT_NEAR(integrate(f, -width / 2, width / 2, 0.0, 0.0, width, 1.0), 0.90, 1e-9);
    EXPECT_NEAR(integrate(f, -12 * width, 12 * width, 0.0, 0.0, width, 1.0), 1.0, 1e-9);
  }
}

TEST(LateralWeight, SigmaFromTheConfidenceInterval) {
  EXPECT_NEAR(normalQuantile(0.95), 1.6448536269514722, 1e-12);
  EXPECT_NEAR(normalQuantile(0.5), 0.0, 1e-12);
  EXPECT_NEAR(lateralSigma(3.5), 1.75 / 1.6448536269514722, 1e-12);
  EXPECT_NEAR(lateralWeight(0.0, 3.5),
              1.0 / (lateralSigma(3.5) * std::sqrt(2.0 * std::numbers::pi)), 1e-12);
  EXPECT_NEAR(lateralWeight(0.7, 3.5), lateralWeight(-0.7, 3.5), 1e-15);
  EXPECT_THROW(normalQuantile(1.0), InvalidArgument);
  EXPECT_THROW(lateralSigma(0.0), InvalidArgument);
}

}  // namespace
}  // namespace srq::risk
