// CACC_PLOEG: the CACC of Ploeg et al. (2011) as Plexe runs it (SUMO's
// MSCFModel_CC::_ploeg): the controller's own command u integrated per step,
//   u_dot = (1/h) (-u + kp (s - r - h v) + kd (v_p - v - h a) + u_p),
// with u_p the predecessor's commanded acceleration received by V2V
// (docs/model.md section 5).
#ifndef SIMCORE_SRC_CACC_PLOEG_CONTROLLER_H_
#define SIMCORE_SRC_CACC_PLOEG_CONTROLLER_H_

#include <algorithm>

#include "lane_view.h"
#include "simcore/params.h"

namespace simcore {

struct PloegState {
  double u_mps2 = 0.0;  // u_i, the command of the step before (after the clamp)
};

// u_dot of Ploeg et al. (2011), before the Euler step.
inline double PloegUDot(const CaccPloegParams& p, double u_mps2, double gap_m,
                        double v_mps, double a_mps2, double v_pred_mps,
                        double u_pred_mps2) {
  const double e = gap_m - p.standstill_m - p.time_gap_s * v_mps;
  const double de = v_pred_mps - v_mps - p.time_gap_s * a_mps2;
  return (-u_mps2 + p.kp_per_s2 * e + p.kd_per_s * de + u_pred_mps2) /
         p.time_gap_s;
}

inline double CaccPloegCommand(const Params& params, const LaneView& lane,
                               PloegState* state) {
  // u_p by V2V; behind a car that sends nothing (an HV) or before its first
  // message, the predecessor's measured acceleration stands in.
  const double u_pred =
      lane.pred_msg.sent_step >= 0 ? lane.pred_msg.u_mps2 : lane.pred_a_mps2;
  const double u_dot =
      PloegUDot(params.cacc_ploeg, state->u_mps2, lane.gap_m, lane.v_mps,
                lane.a_mps2, lane.pred_v_mps, u_pred);
  // The simulator's clamp, applied here too, so that u does not wind up.
  const double u =
      std::clamp(state->u_mps2 + u_dot * params.time.dt_s, -lane.max_decel_mps2,
                 params.kinematics.a_max_mps2);
  state->u_mps2 = u;
  return u;
}

}  // namespace simcore

#endif  // SIMCORE_SRC_CACC_PLOEG_CONTROLLER_H_
