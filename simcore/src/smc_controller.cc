// SMC (PATH CACC), eqs. (5)-(7): predecessor measured now, lead by V2V.
#include "controller.h"
#include "per_car_controllers.h"
#include "simcore/models.h"

namespace simcore {

void SmcController::Decide(const StepView& view, std::span<const int> icvs,
                           double* a_des) {
  const Platoon& p = *view.platoon;
  for (int i : icvs) {
    const double gap =
        BumperGap(view.x_m[i - 1], view.x_m[i], p.length_m[i - 1]);
    SmcInput in;
    in.spacing_error_m = p.gap_m[i] - gap;  // s_des = the initial gap
    in.spacing_error_rate_mps = view.v_mps[i] - view.v_mps[i - 1];
    in.a_pred_mps2 = view.a_mps2[i - 1];
    in.a_lead_mps2 = view.lead_a_msg_mps2;
    in.v_mps = view.v_mps[i];
    in.v_lead_mps = view.lead_v_msg_mps;
    a_des[i] = SmcDesiredAccel(smc_, in);
  }
}

}  // namespace simcore
