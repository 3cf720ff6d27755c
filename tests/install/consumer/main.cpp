// Uses srq::risk from an installed package: checks SRQ's analytic identity (paper IV-C: the
// integral of g over s equals (s_e - s_s) v_max^2 T / 2) and loads a lane map through the
// library's YAML loader, so both the headers and the static library's private dependencies
// (yaml-cpp) reach the consumer. Usage: srq_consumer LANES.yaml; exit status 0 when both hold.
#include <cmath>
#include <cstdio>
#include <exception>

#include "srq/risk/lane_io.hpp"
#include "srq/risk/srq.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: srq_consumer LANES.yaml\n");
    return 2;
  }
  constexpr double kStartM = 10.0;
  constexpr double kEndM = 25.0;
  constexpr double kVMaxMps = 8.0;
  constexpr double kTPredS = 3.0;
  constexpr double kStepM = 0.001;
  double integral = 0.0;
  for (double s = kStartM; s < kEndM + kVMaxMps * kTPredS; s += kStepM) {
    integral += srq::risk::srqG(s + 0.5 * kStepM, kStartM, kEndM, kVMaxMps, kTPredS) * kStepM;
  }
  const double expected = (kEndM - kStartM) * kVMaxMps * kVMaxMps * kTPredS / 2.0;
  if (std::abs(integral - expected) > 1e-3 * expected) {
    std::fprintf(stderr, "integral of g = %.6f, expected %.6f\n", integral, expected);
    return 1;
  }
  try {
    const auto map = srq::loadLaneMapYaml(argv[1]);
    if (map.lanes().empty()) {
      std::fprintf(stderr, "%s: no lanes loaded\n", argv[1]);
      return 1;
    }
    std::printf("srq_consumer: integral of g %.3f (expected %.3f), %zu lanes\n", integral,
                expected, map.lanes().size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
