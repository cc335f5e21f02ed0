// SD, eqs. (3)-(4), on the predecessor's state measured without delay.
#include "controller.h"
#include "per_car_controllers.h"
#include "simcore/models.h"

namespace simcore {

void SdController::Decide(const StepView& view, std::span<const int> icvs,
                          double* a_des) {
  for (int i : icvs) a_des[i] = DecideCar(sd_, view, i);
}

double SdController::DecideCar(const SdParams& sd, const StepView& view,
                               int i) {
  const double gap =
      BumperGap(view.x_m[i - 1], view.x_m[i], view.platoon->length_m[i - 1]);
  return SdDesiredAccel(sd, gap, view.v_mps[i], view.v_mps[i - 1],
                        view.platoon->max_decel_mps2[i]);
}

}  // namespace simcore
