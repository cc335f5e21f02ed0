#include "simcore/models.h"

#include <cmath>

namespace simcore {

double SdDesiredAccel(const SdParams& sd, double gap_m, double v_mps,
                      double v_pred_mps, double max_decel_mps2) {
  if (v_pred_mps >= v_mps) return 0.0;
  const double s_safe = sd.time_headway_s * v_mps + sd.eps_m;  // eq. (3)
  if (gap_m <= s_safe) return -max_decel_mps2;
  // Eq. (4): the paper's v_{i+1} is the predecessor.
  return (v_pred_mps * v_pred_mps - v_mps * v_mps) / (2.0 * (gap_m - s_safe));
}

double SmcDesiredAccel(const SmcParams& smc, const SmcInput& in) {
  const double q = smc.xi + std::sqrt(smc.xi * smc.xi - 1.0);
  const double w = smc.omega_n_radps;
  const double c = smc.c;
  return (1.0 - c) * in.a_pred_mps2 + c * in.a_lead_mps2 -
         (2.0 * smc.xi - c * q) * w * in.spacing_error_rate_mps -
         q * w * c * (in.v_mps - in.v_lead_mps) - w * w * in.spacing_error_m;
}

CollisionOutcome Collide(double m_pred_kg, double v_pred_mps,
                         double m_follower_kg, double v_follower_mps,
                         double restitution) {
  const double mp = m_pred_kg, mf = m_follower_kg, cr = restitution;
  const double sum = mp + mf;
  CollisionOutcome out;
  // Eqs. (14)-(15).
  out.v_pred_mps =
      ((mp - cr * mf) * v_pred_mps + (1.0 + cr) * mf * v_follower_mps) / sum;
  out.v_follower_mps =
      ((mf - cr * mp) * v_follower_mps + (1.0 + cr) * mp * v_pred_mps) / sum;
  // Eq. (16).
  out.energy_loss_j = 0.5 * (mp * v_pred_mps * v_pred_mps +
                             mf * v_follower_mps * v_follower_mps -
                             mp * out.v_pred_mps * out.v_pred_mps -
                             mf * out.v_follower_mps * out.v_follower_mps);
  return out;
}

}  // namespace simcore
