// MS_ACC: the ACC of Milanes & Shladover (2014, 2016) with the dynamic gap
// margin of Xiao et al. (2018), as Eclipse SUMO's MSCFModel_ACC runs it:
// speed control far from the predecessor, gap control near it (a hysteresis
// band between), the gap law split into gap, gap-closing and
// collision-avoidance modes, and SUMO's safe-speed override
// (docs/model.md section 5). SUMO returns a speed for the next step; here the
// law's acceleration is the command, which the actuator lag then follows.
#ifndef SIMCORE_SRC_MS_ACC_CONTROLLER_H_
#define SIMCORE_SRC_MS_ACC_CONTROLLER_H_

#include <algorithm>
#include <cmath>

#include "lane_view.h"
#include "simcore/params.h"

namespace simcore {

// A car's control mode, kept from step to step (SUMO's ACC_ControlMode):
// 0 speed control, 1 gap control.
struct MsAccState {
  int mode = 0;
};

// Xiao et al. (2018)'s margin on the spacing error [m] at speed v.
inline double MsGapMargin(double v_mps) {
  if (v_mps < 10.8) return 2.0;
  if (v_mps <= 15.0) return 75.0 / v_mps - 5.0;
  return 0.0;
}

// MSCFModel_ACC::accelGapControl: g = the gap less minGap (SUMO's gap2pred).
inline double MsAccGapLaw(const MsAccParams& p, double time_gap_s, double g_m,
                          double v_mps, double v_pred_mps, double length_m,
                          double v_err_mps) {
  const double e = g_m - time_gap_s * v_mps - length_m - MsGapMargin(v_mps);
  const double dv = v_pred_mps - v_mps;
  if (std::fabs(e) < 0.2 && std::fabs(v_err_mps) < 0.1)
    return p.gc_gain_speed_per_s * dv + p.gc_gain_space_per_s2 * e;  // gap
  if (e < 0.0)  // collision avoidance
    return p.ca_gain_speed_per_s * dv + p.ca_gain_space_per_s2 * e;
  return p.gcc_gain_speed_per_s * dv + p.gcc_gain_space_per_s2 * e;  // closing
}

// MSCFModel_ACC::_v: the mode by the gap (speed control above
// speed_control_gap_m, gap control below gap_control_gap_m, the previous
// mode between), then its law.
inline double MsAccLaw(const MsAccParams& p, double time_gap_s,
                       const LaneView& lane, double v_pred_mps, int* mode) {
  const double g = lane.gap_m - p.min_gap_m;
  const double v_err = lane.v_mps - lane.cruise_v_mps;
  if (g > p.speed_control_gap_m) {
    *mode = 0;
  } else if (g < p.gap_control_gap_m) {
    *mode = 1;
  }
  if (*mode == 0) return p.speed_gain_per_s * v_err;
  return MsAccGapLaw(p, time_gap_s, g, lane.v_mps, v_pred_mps, lane.length_m,
                     v_err);
}

// SUMO's override (MSCFModel_ACC::followSpeed with
// MSCFModel::maximumSafeFollowSpeed, the ballistic stop speed): the largest
// acceleration allowed, (v1 - v) / T + margin / dt, where v1 is the speed after
// the headway T from which the car still stops behind a predecessor that
// brakes at max(D_i, D_{i-1}) from now.
inline double MsSafeAccelCap(double time_gap_s, double margin_mps, double dt_s,
                             double g_m, const LaneView& lane) {
  const double b = lane.max_decel_mps2;
  const double b_pred = std::max(b, lane.pred_max_decel_mps2);
  const double g = g_m + lane.pred_v_mps * lane.pred_v_mps / (2.0 * b_pred);
  const double half = b * time_gap_s / 2.0;
  const double arg = half * half + b * (2.0 * g - time_gap_s * lane.v_mps);
  const double v1 = arg > 0.0 ? std::max(0.0, -half + std::sqrt(arg)) : 0.0;
  return (v1 - lane.v_mps) / time_gap_s + margin_mps / dt_s;
}

inline double MsAccCommand(const Params& params, const LaneView& lane,
                           MsAccState* state) {
  const MsAccParams& p = params.ms_acc;
  const double law =
      MsAccLaw(p, p.time_gap_s, lane, lane.pred_v_mps, &state->mode);
  const double cap =
      MsSafeAccelCap(p.time_gap_s, p.override_mps, params.time.dt_s,
                     lane.gap_m - p.min_gap_m, lane);
  return std::min(law, cap);
}

}  // namespace simcore

#endif  // SIMCORE_SRC_MS_ACC_CONTROLLER_H_
