#include "simcore/models.h"

#include <cmath>

namespace simcore {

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
