// MS_CACC: the CACC of Milanes & Shladover (2014, 2016) as Eclipse SUMO's
// MSCFModel_CACC runs it: speed control at a time gap above 2 s, gap control
// below 1.5 s (the previous mode between); in gap control, behind a
// predecessor whose V2V messages arrive, the speed-increment laws of the gap,
// gap-closing and collision-avoidance modes, and behind one that sends
// nothing (an HV, or before its first message) SUMO's fallback: MS_ACC's law
// with the ACC time gap. SUMO's safe-speed override caps the command
// (docs/model.md section 5).
#ifndef SIMCORE_SRC_MS_CACC_CONTROLLER_H_
#define SIMCORE_SRC_MS_CACC_CONTROLLER_H_

#include <algorithm>
#include <limits>

#include "lane_view.h"
#include "ms_acc_controller.h"
#include "simcore/params.h"

namespace simcore {

// [s] SUMO's CACC gains are speed increments per step of 0.1 s
// (MSCFModel_CACC::_v scales them so at shorter steps): the command is the
// increment / 0.1 s at any step.
inline constexpr double kMsCaccGainStepS = 0.1;

struct MsCaccState {
  int mode = 0;           // SUMO's CACC_ControlMode: 0 speed, 1 gap control
  int acc_mode = 0;       // the ACC fallback's own mode (MsAccState::mode)
  bool fallback = false;  // the last command was the ACC fallback's
};

// MSCFModel_CACC::speedGapControl behind a CACC: e = g - minGap - T v, its
// rate e' = v_p - v - T a (Milanes & Shladover; SUMO's code writes + T a).
inline double MsCaccGapLaw(const MsCaccParams& p, double min_gap_m, double g_m,
                           double v_mps, double a_mps2, double v_pred_mps,
                           double v_err_mps) {
  const double e = g_m - min_gap_m - p.time_gap_s * v_mps;
  const double e1 = v_pred_mps - v_mps - p.time_gap_s * a_mps2;
  double dv = 0.0;
  if (e > 0.0 && e < 0.2 && v_err_mps < 0.1) {
    dv = p.gc_gain_gap * e + p.gc_gain_gap_dot * e1;  // gap
  } else if (e < 0.0) {
    dv = p.ca_gain_gap * e + p.ca_gain_gap_dot * e1;  // collision avoidance
  } else {
    dv = p.gcc_gain_gap * e + p.gcc_gain_gap_dot * e1;  // gap closing
  }
  return dv / kMsCaccGainStepS;
}

inline double MsCaccCommand(const Params& params, const LaneView& lane,
                            MsCaccState* state) {
  const MsCaccParams& p = params.ms_cacc;
  const MsAccParams& acc = params.ms_acc;
  const double g = lane.gap_m - acc.min_gap_m;  // SUMO's gap2pred
  const double v_err = lane.v_mps - lane.cruise_v_mps;
  const double time_gap = lane.v_mps > 0.0
                              ? g / lane.v_mps
                              : std::numeric_limits<double>::infinity();
  if (time_gap > p.speed_control_time_gap_s) {
    state->mode = 0;
  } else if (time_gap < p.gap_control_time_gap_s) {
    state->mode = 1;
  }
  const bool connected = lane.pred_msg.sent_step >= 0;
  state->fallback = state->mode == 1 && !connected;
  double law = 0.0;
  if (state->mode == 0) {
    law = p.speed_gain_per_s * v_err;
  } else if (connected) {
    law = MsCaccGapLaw(p, acc.min_gap_m, g, lane.v_mps, lane.a_mps2,
                       lane.pred_msg.v_mps, v_err);
  } else {
    law = MsAccLaw(acc, p.acc_time_gap_s, lane, lane.pred_v_mps,
                   &state->acc_mode);
  }
  const double cap = MsSafeAccelCap(p.time_gap_s, std::min(p.override_mps, g),
                                    params.time.dt_s, g, lane);
  return std::min(law, cap);
}

}  // namespace simcore

#endif  // SIMCORE_SRC_MS_CACC_CONTROLLER_H_
