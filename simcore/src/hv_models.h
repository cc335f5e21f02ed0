// The car-following driver models beside the paper's (hv.model = idm, gipps,
// ovm; docs/model.md section 4, "Other driver models") as pure per-lane
// functions of what the driver perceives and its own parameters. The
// simulator's drivers (hv_following.h) call them on what each driver saw
// RT_i ago; the verification tests (tests/simcore/hv_models_test.cc) call
// them in the sources' own harnesses.
#ifndef SIMCORE_SRC_HV_MODELS_H_
#define SIMCORE_SRC_HV_MODELS_H_

#include <algorithm>
#include <cmath>

#include "simcore/params.h"

namespace simcore::hv_models {

// What a driver perceives of its lane: the bumper gap to its predecessor,
// its own speed and the predecessor's.
struct Perceived {
  double gap_m = 0.0;
  double v_mps = 0.0;
  double v_pred_mps = 0.0;
};

// x^delta: exact products for the integral exponents 1..8 (IDM's 4 among
// them), so that the default model needs no libm; libm's pow otherwise.
inline double PowDelta(double x, double delta) {
  const int k = static_cast<int>(delta);
  if (k == delta && k >= 1 && k <= 8) {
    double r = x;
    for (int i = 1; i < k; ++i) r *= x;
    return r;
  }
  return std::pow(x, delta);
}

// --- IDM, Treiber, Hennecke & Helbing 2000 (Phys. Rev. E 62, 1805), eqs. (2)
// and (3). The gap is kept above 1 mm so that a closed gap gives a finite
// (and far beyond any car's) deceleration.
inline constexpr double kIdmMinGapM = 1e-3;

// s*(v, dv) = s0 + v T + v dv / (2 sqrt(a b)), dv = v - v_pred (approach
// rate).
inline double IdmDesiredGap(const IdmParams& p, double v_mps, double dv_mps) {
  return p.min_gap_m + v_mps * p.time_headway_s +
         v_mps * dv_mps /
             (2.0 * std::sqrt(p.max_accel_mps2 * p.comfortable_decel_mps2));
}

// a = a_max (1 - (v / v0)^delta - (s* / s)^2).
inline double IdmAccel(const IdmParams& p, const Perceived& in) {
  const double v0 = p.desired_speed_kmh / 3.6;
  const double s_star = IdmDesiredGap(p, in.v_mps, in.v_mps - in.v_pred_mps);
  const double s = std::max(in.gap_m, kIdmMinGapM);
  const double ratio = s_star / s;
  return p.max_accel_mps2 *
         (1.0 - PowDelta(in.v_mps / v0, p.delta) - ratio * ratio);
}

// The equilibrium gap at speed v (dv = 0, a = 0):
// s_e(v) = (s0 + v T) / sqrt(1 - (v / v0)^delta), for 0 <= v < v0.
inline double IdmEquilibriumGap(const IdmParams& p, double v_mps) {
  const double v0 = p.desired_speed_kmh / 3.6;
  return (p.min_gap_m + v_mps * p.time_headway_s) /
         std::sqrt(1.0 - PowDelta(v_mps / v0, p.delta));
}

// --- Gipps 1981 (Transp. Res. B 15, 105), one driver's own figures.
struct GippsDriver {
  double accel_mps2 = 1.7;          // a_n > 0
  double brake_mps2 = -3.4;         // b_n < 0, the hardest braking it intends
  double size_m = 6.5;              // s_{n-1}: its predecessor's effective size
  double desired_mps = 20.0;        // V_n
  double leader_brake_mps2 = -3.2;  // b^, its estimate of b_{n-1} (< 0)
  double tau_s = 2.0 / 3.0;         // tau
};

// Gipps' simulations: b^ = min(-3.0, (b_n - 3.0) / 2).
inline double GippsLeaderEstimate(double brake_mps2) {
  return std::min(-3.0, (brake_mps2 - 3.0) / 2.0);
}

// The driver's speed tau from now, from eqs. (1) and (6) (theta = tau / 2):
// the smaller of the free-road speed
//   v + 2.5 a tau (1 - v / V) sqrt(0.025 + v / V)
// and the safe speed
//   b tau + sqrt(b^2 tau^2 - b (2 (x_{n-1} - s_{n-1} - x_n) - v tau
//                                 - v_{n-1}^2 / b^)),
// never below 0 (a negative radicand, a gap already unsafe, gives b tau).
// `space_m` = x_{n-1} - s_{n-1} - x_n (front bumpers).
inline double GippsSpeed(const GippsDriver& d, double space_m, double v_mps,
                         double v_pred_mps) {
  const double tau = d.tau_s;
  const double r = v_mps / d.desired_mps;
  const double v_free = v_mps + 2.5 * d.accel_mps2 * tau * (1.0 - r) *
                                    std::sqrt(0.025 + std::max(r, 0.0));
  const double b = d.brake_mps2;
  const double radicand =
      b * b * tau * tau - b * (2.0 * space_m - v_mps * tau -
                               v_pred_mps * v_pred_mps / d.leader_brake_mps2);
  const double v_safe = b * tau + std::sqrt(std::max(radicand, 0.0));
  return std::max(0.0, std::min(v_free, v_safe));
}

// The command in a simulator of step dt: the constant acceleration that
// reaches Gipps' speed tau later, (v(t + tau) - v) / tau. pred_length_m is
// the predecessor's physical length; the effective size is at least it.
inline double GippsAccel(const GippsDriver& d, const Perceived& in,
                         double pred_length_m) {
  const double size = std::max(d.size_m, pred_length_m);
  const double space = in.gap_m + pred_length_m - size;
  return (GippsSpeed(d, space, in.v_mps, in.v_pred_mps) - in.v_mps) / d.tau_s;
}

// --- OVM, Bando, Hasebe, Nakayama, Shibata & Sugiyama 1995 (Phys. Rev. E 51,
// 1035), with the optimal-velocity function calibrated by Bando et al. (J.
// Phys. I France 5, 1389, 1995): V(dx) = 16.8 (tanh(0.086 (dx - 25)) +
// 0.913) m/s, a = 2 1/s. dx is the headway, front bumper to front bumper.
inline double OvmOptimalVelocity(const OvmParams& p, double headway_m) {
  return p.v_scale_mps *
         (std::tanh(p.c_per_m * (headway_m - p.inflection_m)) + p.offset);
}

// V'(dx) = v_scale c (1 - tanh^2): Bando's uniform flow at headway h is
// linearly stable exactly when a > 2 V'(h).
inline double OvmSlope(const OvmParams& p, double headway_m) {
  const double t = std::tanh(p.c_per_m * (headway_m - p.inflection_m));
  return p.v_scale_mps * p.c_per_m * (1.0 - t * t);
}

// dv/dt = a (V(dx) - v).
inline double OvmAccel(const OvmParams& p, double headway_m, double v_mps) {
  return p.sensitivity_per_s * (OvmOptimalVelocity(p, headway_m) - v_mps);
}

}  // namespace simcore::hv_models

#endif  // SIMCORE_SRC_HV_MODELS_H_
