// DB, eq. (2): full braking from the step the lead's brake event arrives.
#include "controller.h"
#include "per_car_controllers.h"

namespace simcore {

void DbController::Decide(const StepView& view, std::span<const int> icvs,
                          double* a_des) {
  for (int i : icvs) {
    const double d = view.platoon->max_decel_mps2[i];
    a_des[i] = (view.lead_brake_received && view.v_mps[i] > 0.0) ? -d : 0.0;
  }
}

}  // namespace simcore
