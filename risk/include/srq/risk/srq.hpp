#pragma once
// Simplified reachability quantification (paper IV-C) and the lateral density (paper IV-D), as
// pure scalar functions.

namespace srq::risk {

/// g(s), general closed form: the measure of phantom initial states
/// (x, v) in [s_s, s_e] x [0, v_max] that reach s within T_pred, i.e. the integral over
/// x in [max(s_s, s - v_max T), min(s_e, s)] of (v_max - (s - x) / T) dx.
/// Support [s_s, s_e + v_max T]; 0 outside. Units [m^2/s]. Valid for any PVS length.
/// @throws InvalidArgument if s_end < s_start, v_max < 0 or t_pred <= 0.
double srqG(double s_m, double s_start_m, double s_end_m, double v_max_mps, double t_pred_s);

/// The paper's three-piece formula for g(s) (paper eq. g, intervals I1, I2, I3), 0 outside
/// [s_s, s_e + v_max T]. Only defined for s_e - s_s <= v_max T (as the paper assumes).
/// @throws InvalidArgument if s_e - s_s > v_max T (or on the domain errors of srqG).
double srqGPaper(double s_m, double s_start_m, double s_end_m, double v_max_mps, double t_pred_s);

/// o(s) = (s_e - s_s) g(s) (paper eq. o): occlusion risk including the chance that a vehicle
/// exists in a longer PVS [m^3/s].
double srqO(double s_m, double s_start_m, double s_end_m, double v_max_mps, double t_pred_s);

/// Standard normal quantile Z(p) for p in (0, 1). @throws InvalidArgument outside.
double normalQuantile(double p);

/// sigma of w(d) = (lane width / 2) / Z(1 - (1 - confidence) / 2) [m] (paper IV-D).
double lateralSigma(double lane_width_m, double confidence = 0.9);

/// w(d): N(0, sigma^2) density at lateral offset d [1/m] with sigma = lateralSigma(width).
double lateralWeight(double d_m, double lane_width_m, double confidence = 0.9);

}  // namespace srq::risk
