// DB, eq. (2): full braking from the step the lead's brake event arrives
// (V2V), while the car moves.
#ifndef SIMCORE_SRC_DB_CONTROLLER_H_
#define SIMCORE_SRC_DB_CONTROLLER_H_

#include "lane_view.h"
#include "simcore/params.h"

namespace simcore {

inline double DbCommand(const Params& /*params*/, const LaneView& lane) {
  return (lane.lead_brake_received && lane.v_mps > 0.0) ? -lane.max_decel_mps2
                                                        : 0.0;
}

}  // namespace simcore

#endif  // SIMCORE_SRC_DB_CONTROLLER_H_
