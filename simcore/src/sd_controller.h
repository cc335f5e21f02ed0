// SD, eqs. (3)-(4), on the predecessor's state measured without delay (also
// TKED's fallback).
#ifndef SIMCORE_SRC_SD_CONTROLLER_H_
#define SIMCORE_SRC_SD_CONTROLLER_H_

#include "lane_view.h"
#include "simcore/models.h"
#include "simcore/params.h"

namespace simcore {

inline double SdCommand(const Params& params, const LaneView& lane) {
  return SdDesiredAccel(params.sd, lane.gap_m, lane.v_mps, lane.pred_v_mps,
                        lane.max_decel_mps2);
}

}  // namespace simcore

#endif  // SIMCORE_SRC_SD_CONTROLLER_H_
