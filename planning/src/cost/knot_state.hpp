#pragma once
// Layout of one knot's parameter block in the PJSO problem: x_k = (s_k, v_k, a_k, j_{k-1}),
// the jerk being that of the interval ending at knot k (x_0's jerk slot is unused). One block
// per knot keeps the problem block-banded with half as many parameter blocks as separate
// (s, v, a) and j blocks.

namespace srq::planning::cost {

constexpr int kKnotSize = 4;  ///< parameters per knot block
constexpr int kS = 0;         ///< [m] route s
constexpr int kV = 1;         ///< [m/s] speed
constexpr int kA = 2;         ///< [m/s^2] acceleration
constexpr int kJ = 3;         ///< [m/s^3] jerk of the interval ending at this knot

}  // namespace srq::planning::cost
