// The model's formulas as plain functions of plain inputs, so that each can be
// checked by hand (the simulator and the controllers' per-lane kernels call
// these; inline, so that they join the step loop).
#ifndef SIMCORE_MODELS_H_
#define SIMCORE_MODELS_H_

#include <cmath>

#include "simcore/params.h"

namespace simcore {

// The bumper gap of a car to its predecessor [m]: from the predecessor's rear
// bumper to the car's front bumper. Positions are front bumpers, so the
// predecessor's rear is at x_pred - L_pred.
inline double BumperGap(double x_pred_m, double x_m, double pred_length_m) {
  return x_pred_m - x_m - pred_length_m;
}

// Eq. (1) after onset: alpha * (v_pred - v), both taken one step back.
inline double HvDesiredAccel(double alpha_per_s, double v_pred_prev_mps,
                             double v_prev_mps) {
  return alpha_per_s * (v_pred_prev_mps - v_prev_mps);
}

// Eqs. (3)-(4). s = bumper gap to the predecessor [m]; returns a_des before the
// [-D, a_max] clamp (the branch s <= s_safe returns -max_decel).
inline double SdDesiredAccel(const SdParams& sd, double gap_m, double v_mps,
                             double v_pred_mps, double max_decel_mps2) {
  if (v_pred_mps >= v_mps) return 0.0;
  const double s_safe = sd.time_headway_s * v_mps + sd.eps_m;  // eq. (3)
  if (gap_m <= s_safe) return -max_decel_mps2;
  // Eq. (4): the paper's v_{i+1} is the predecessor.
  return (v_pred_mps * v_pred_mps - v_mps * v_mps) / (2.0 * (gap_m - s_safe));
}

struct SmcInput {
  double spacing_error_m;  // e = s_des - s (positive when closer than desired)
  double spacing_error_rate_mps;  // de = v - v_pred
  double a_pred_mps2;             // predecessor's actual acceleration at step k
  double a_lead_mps2;             // lead's acceleration (V2V, delayed)
  double v_mps;                   // own speed
  double v_lead_mps;              // lead's speed (V2V, delayed)
};
// Eq. (7), before the clamp.
inline double SmcDesiredAccel(const SmcParams& smc, const SmcInput& in) {
  const double q = smc.xi + std::sqrt(smc.xi * smc.xi - 1.0);
  const double w = smc.omega_n_radps;
  const double c = smc.c;
  return (1.0 - c) * in.a_pred_mps2 + c * in.a_lead_mps2 -
         (2.0 * smc.xi - c * q) * w * in.spacing_error_rate_mps -
         q * w * c * (in.v_mps - in.v_lead_mps) - w * w * in.spacing_error_m;
}

// Eq. (13) with the stop rule: x += v dt, v += a dt (v >= 0),
// a = (tau - dt)/tau a + dt/tau a_des, and a stopped car with a < 0 gets a = 0.
struct CarState {
  double x_m;
  double v_mps;
  double a_mps2;
};
inline void Integrate(double dt_s, double tau_s, double a_des_mps2,
                      CarState* s) {
  const double v_old = s->v_mps;
  const double a_old = s->a_mps2;
  s->x_m += v_old * dt_s;
  double v = v_old + a_old * dt_s;
  if (v < 0.0) v = 0.0;
  double a = (tau_s - dt_s) / tau_s * a_old + dt_s / tau_s * a_des_mps2;
  if (v == 0.0 && a < 0.0) a = 0.0;
  s->v_mps = v;
  s->a_mps2 = a;
}

// Eqs. (14)-(16): speeds after a contact of predecessor p and follower f with
// restitution c_r, and the kinetic energy lost.
struct CollisionOutcome {
  double v_pred_mps;
  double v_follower_mps;
  double energy_loss_j;
};
CollisionOutcome Collide(double m_pred_kg, double v_pred_mps,
                         double m_follower_kg, double v_follower_mps,
                         double restitution);

}  // namespace simcore

#endif  // SIMCORE_MODELS_H_
