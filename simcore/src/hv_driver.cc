#include "hv_driver.h"

#include <algorithm>
#include <cstddef>

namespace simcore {

PaperDriver::PaperDriver(const Params& params)
    : dt_s_(params.time.dt_s), settings_(hv_paper::SettingsOf(params)) {}

void PaperDriver::BeginIteration(const Platoon& platoon) {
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
  if (settings_.delayed) {
    hist_len_ = max_delay + 1;
    v_hist_.assign(static_cast<size_t>(n) * hist_len_, platoon.v0_mps);
  } else {
    v_now_.assign(n, platoon.v0_mps);
    v_prev_.assign(n, platoon.v0_mps);
  }
}

std::unique_ptr<Driver> MakePaperDriver(const Params& params) {
  return std::make_unique<PaperDriver>(params);
}

}  // namespace simcore
