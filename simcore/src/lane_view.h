// What one car sees at the start of a step (a lane of the step): the input of
// the per-car models' pure command functions (internal to simcore). A lane
// view is plain values, so that one kernel can later run over a batch of
// lanes; a model's state (an integrator, a delay buffer) is not in the view
// but passed to its kernel explicitly.
#ifndef SIMCORE_SRC_LANE_VIEW_H_
#define SIMCORE_SRC_LANE_VIEW_H_

#include "simcore/models.h"
#include "step_view.h"
#include "v2v_channel.h"

namespace simcore {

struct LaneView {
  int step = 0;  // k
  int car = 0;   // 0-based index (>= 1: every lane has a predecessor)
  // Own state at step k, and the car's own figures.
  double x_m = 0.0, v_mps = 0.0, a_mps2 = 0.0;
  double max_decel_mps2 = 0.0;       // D_i
  double initial_gap_m = 0.0;        // the bumper gap at step 0 (SMC's s_des)
  double length_m = 0.0;             // its own length
  double cruise_v_mps = 0.0;         // v0: the platoon's speed at step 0, which
                                     // the cruise controls of ACC and MS_* hold
  double pred_max_decel_mps2 = 0.0;  // D_{i-1}
  // The predecessor measured now (on-board sensors, no delay).
  double gap_m = 0.0;  // bumper gap to it
  double pred_v_mps = 0.0, pred_a_mps2 = 0.0;
  // V2V (v2v_channel.h): the predecessor's and the lead's delayed messages.
  // An HV sends nothing: behind one, pred_msg is left as nothing received
  // (sent_step = -1; the CACCs' fallbacks, docs/model.md section 5).
  V2vMessage pred_msg;
  V2vMessage lead_msg;
  bool lead_brake_received = false;
};

// Car i's lane of `view` (1 <= i < view.n).
inline LaneView MakeLaneView(const StepView& view, int i) {
  const Platoon& p = *view.platoon;
  LaneView lane;
  lane.step = view.step;
  lane.car = i;
  lane.x_m = view.x_m[i];
  lane.v_mps = view.v_mps[i];
  lane.a_mps2 = view.a_mps2[i];
  lane.max_decel_mps2 = p.max_decel_mps2[i];
  lane.initial_gap_m = p.gap_m[i];
  lane.length_m = p.length_m[i];
  lane.cruise_v_mps = p.v0_mps;
  lane.pred_max_decel_mps2 = p.max_decel_mps2[i - 1];
  lane.gap_m = BumperGap(view.x_m[i - 1], view.x_m[i], p.length_m[i - 1]);
  lane.pred_v_mps = view.v_mps[i - 1];
  lane.pred_a_mps2 = view.a_mps2[i - 1];
  if (view.msg) {
    if (!view.type || view.type[i - 1] != VehicleType::kHV)
      lane.pred_msg = view.msg[i - 1];
    lane.lead_msg.sent_step = view.msg[0].sent_step;
  }
  lane.lead_msg.v_mps = view.lead_v_msg_mps;
  lane.lead_msg.a_mps2 = view.lead_a_msg_mps2;
  lane.lead_brake_received = view.lead_brake_received;
  return lane;
}

}  // namespace simcore

#endif  // SIMCORE_SRC_LANE_VIEW_H_
