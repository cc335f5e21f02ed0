// SMC (PATH CACC), eqs. (5)-(7): the predecessor measured now, the lead by
// V2V; the desired spacing is the initial gap.
#ifndef SIMCORE_SRC_SMC_CONTROLLER_H_
#define SIMCORE_SRC_SMC_CONTROLLER_H_

#include "lane_view.h"
#include "simcore/models.h"
#include "simcore/params.h"

namespace simcore {

inline double SmcCommand(const Params& params, const LaneView& lane) {
  SmcInput in;
  in.spacing_error_m = lane.initial_gap_m - lane.gap_m;  // s_des - s
  in.spacing_error_rate_mps = lane.v_mps - lane.pred_v_mps;
  in.a_pred_mps2 = lane.pred_a_mps2;
  in.a_lead_mps2 = lane.lead_msg.a_mps2;
  in.v_mps = lane.v_mps;
  in.v_lead_mps = lane.lead_msg.v_mps;
  return SmcDesiredAccel(params.smc, in);
}

}  // namespace simcore

#endif  // SIMCORE_SRC_SMC_CONTROLLER_H_
