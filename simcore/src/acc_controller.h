// ACC: the constant-time-gap ACC of Rajamani (2012) eq. 6.18 as Plexe runs
// it (SUMO's MSCFModel_CC::_acc), behind its cruise control (Rajamani eq.
// 5.5, MSCFModel_CC::_cc): the smaller of the two commands wins, and beyond
// the radar's 250 m the cruise control alone (docs/model.md section 5).
#ifndef SIMCORE_SRC_ACC_CONTROLLER_H_
#define SIMCORE_SRC_ACC_CONTROLLER_H_

#include <algorithm>

#include "lane_view.h"
#include "simcore/params.h"

namespace simcore {

// [m] Plexe's radar range: beyond it the ACC sees no predecessor.
inline constexpr double kAccRadarRangeM = 250.0;

// Rajamani eq. 5.5 with K_i = 0, bounded: the speed held is v0.
inline double CruiseControlAccel(const AccParams& p, double v_mps,
                                 double v_des_mps) {
  return std::min(
      p.cc_max_accel_mps2,
      std::max(-p.cc_max_decel_mps2, -p.cc_gain_per_s * (v_mps - v_des_mps)));
}

// Rajamani eq. 6.18: u = -(1/T) (v - v_p + lambda (-s + T v + s0)).
inline double AccAccel(const AccParams& p, double gap_m, double v_mps,
                       double v_pred_mps) {
  return -1.0 / p.time_gap_s *
         (v_mps - v_pred_mps +
          p.lambda_per_s * (-gap_m + p.time_gap_s * v_mps + p.standstill_m));
}

inline double AccCommand(const Params& params, const LaneView& lane) {
  const double cc =
      CruiseControlAccel(params.acc, lane.v_mps, lane.cruise_v_mps);
  const double acc =
      AccAccel(params.acc, lane.gap_m, lane.v_mps, lane.pred_v_mps);
  return (lane.gap_m > kAccRadarRangeM || cc < acc) ? cc : acc;
}

}  // namespace simcore

#endif  // SIMCORE_SRC_ACC_CONTROLLER_H_
