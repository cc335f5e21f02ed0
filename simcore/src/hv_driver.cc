#include "hv_driver.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace simcore {

int ReactionSteps(double reaction_time_s, double dt_s) {
  return static_cast<int>(std::ceil(reaction_time_s / dt_s - 1e-9));
}

HvDriver::HvDriver(const Params& params)
    : dt_s_(params.time.dt_s),
      delayed_(params.hv.reaction == HvReaction::kDelayed),
      brake_light_mps2_(-params.hv.brake_light_threshold_mps2),
      commanded_lights_(params.hv.brake_lights == BrakeLights::kCommanded),
      looming_radps_(params.hv.looming_threshold_radps) {}

void HvDriver::BeginIteration(const Platoon& platoon) {
  platoon_ = &platoon;
  const int n = platoon.n;
  reaction_steps_.assign(n, 0);
  int max_delay = 0;
  for (int i = 1; i < n; ++i) {
    reaction_steps_[i] = ReactionSteps(platoon.reaction_time_s[i], dt_s_);
    max_delay = std::max(max_delay, reaction_steps_[i]);
  }
  brake_step_.assign(n, -1);
  cue_step_.assign(n, -1);
  if (delayed_) {
    hist_len_ = max_delay + 1;
    v_hist_.assign(static_cast<size_t>(n) * hist_len_, platoon.v0_mps);
  } else {
    v_now_.assign(n, platoon.v0_mps);
    v_prev_.assign(n, platoon.v0_mps);
  }
}

}  // namespace simcore
