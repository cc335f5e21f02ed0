// What a car's controller sees at the start of a step: the output of the
// simulator's Sense stage, the input of the ICV controllers and of TKED's
// problem (internal to simcore).
#ifndef SIMCORE_SRC_STEP_VIEW_H_
#define SIMCORE_SRC_STEP_VIEW_H_

#include "simcore/platoon.h"
#include "simcore/types.h"
#include "v2v_channel.h"

namespace simcore {

// The world at the start of step k as the ICVs see it (arrays index 0 = car 1).
struct StepView {
  int step = 0;  // k
  int n = 0;
  const double* x_m = nullptr;         // positions at step k
  const double* v_mps = nullptr;       // speeds at step k
  const double* a_mps2 = nullptr;      // actual accelerations at step k
  const double* v_prev_mps = nullptr;  // speeds at step k - 1 (v0 at k = 0)
  // Per car, the step at which its brake lights came on, and the step at which
  // its driver's reaction clock started (its predecessor's lights or the
  // looming cue; docs/model.md section 4); -1 while not. Both -1 everywhere
  // under hv.reaction = delayed, where lights play no part.
  const int* brake_step = nullptr;
  const int* cue_step = nullptr;
  const VehicleType* type = nullptr;
  const Platoon* platoon =
      nullptr;  // masses, lengths, max decels, initial gaps
  // V2V (v2v_channel.h): per car, the message the others hold of it (car i's
  // predecessor's is msg[i - 1], the lead's msg[0]); null in hand-built views
  // that need none.
  const V2vMessage* msg = nullptr;
  // The lead's message as above (its state at step k - comm_delay, the
  // initial state while k < comm_delay) and whether its brake event has
  // arrived.
  double lead_v_msg_mps = 0.0;
  double lead_a_msg_mps2 = 0.0;
  bool lead_brake_received = false;
  // V2V quality (docs/model.md section 11.3): per car, 1 when its message
  // arrived at this step, 0 when the one held is older (lost or late; its age
  // is step - msg[i].sent_step). A controller with a fallback reads it; every
  // controller otherwise holds the last value received.
  const char* msg_fresh = nullptr;
};

}  // namespace simcore

#endif  // SIMCORE_SRC_STEP_VIEW_H_
