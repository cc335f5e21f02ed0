// SMC (PATH CACC), eqs. (5)-(7): the predecessor measured now, the lead by
// V2V; the desired spacing is the initial gap. CACC_PATH is the same kernel
// (Rajamani eq. 7.39) with Plexe's gains and its constant spacing.
#ifndef SIMCORE_SRC_SMC_CONTROLLER_H_
#define SIMCORE_SRC_SMC_CONTROLLER_H_

#include "lane_view.h"
#include "simcore/models.h"
#include "simcore/params.h"

namespace simcore {

// Eq. (7) of the paper (Rajamani eq. 7.39) for gains `gains` and the desired
// bumper gap `s_des_m`.
inline double PathCaccCommand(const SmcParams& gains, double s_des_m,
                              const LaneView& lane) {
  SmcInput in;
  in.spacing_error_m = s_des_m - lane.gap_m;  // s_des - s
  in.spacing_error_rate_mps = lane.v_mps - lane.pred_v_mps;
  in.a_pred_mps2 = lane.pred_a_mps2;
  in.a_lead_mps2 = lane.lead_msg.a_mps2;
  in.v_mps = lane.v_mps;
  in.v_lead_mps = lane.lead_msg.v_mps;
  return SmcDesiredAccel(gains, in);
}

inline double SmcCommand(const Params& params, const LaneView& lane) {
  return PathCaccCommand(params.smc, lane.initial_gap_m, lane);
}

// CACC_PATH: Plexe's CACC (C1 = 0.5, xi = 1, omega_n = 0.2 rad/s, 5 m).
inline double CaccPathCommand(const Params& params, const LaneView& lane) {
  return PathCaccCommand(params.cacc_path.gains, params.cacc_path.spacing_m,
                         lane);
}

}  // namespace simcore

#endif  // SIMCORE_SRC_SMC_CONTROLLER_H_
