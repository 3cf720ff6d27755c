#pragma once
// The paper's discomfort score (Evaluation, Metrics; from Yu et al. 2019):
//   (1/T) * integral_0^T max(0, |a(t)| - a_th) dt,  a_th = 4 m/s^2 in the paper.

#include <vector>

namespace srq::planning {

/// Discomfort score [m/s^2] of an acceleration trace, a(t) linear between samples (the integral
/// is exact for that interpolation, including crossings of +-a_th and 0).
/// @param t_s strictly increasing sample times [s]
/// @param a_mps2 acceleration at t_s [m/s^2]
/// @param a_th_mps2 threshold [m/s^2] (>= 0)
/// @return 0 for fewer than 2 samples
/// @throws InvalidArgument on size mismatch, non-increasing t, non-finite values or a_th < 0.
double discomfortScore(const std::vector<double>& t_s, const std::vector<double>& a_mps2,
                       double a_th_mps2 = 4.0);

}  // namespace srq::planning
