#include "hv_driver.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "simcore/models.h"

namespace simcore {

int ReactionSteps(double reaction_time_s, double dt_s) {
  return static_cast<int>(std::ceil(reaction_time_s / dt_s - 1e-9));
}

HvDriver::HvDriver(const Params& params)
    : dt_s_(params.time.dt_s),
      delayed_(params.hv.reaction == HvReaction::kDelayed),
      brake_light_mps2_(-params.hv.brake_light_threshold_mps2) {}

void HvDriver::BeginIteration(const Platoon& platoon) {
  platoon_ = &platoon;
  const int n = platoon.n;
  reaction_steps_.assign(n, 0);
  int max_delay = 0;
  for (int i = 1; i < n; ++i) {
    reaction_steps_[i] = ReactionSteps(platoon.reaction_time_s[i], dt_s_);
    max_delay = std::max(max_delay, reaction_steps_[i]);
  }
  if (delayed_) {
    hist_len_ = max_delay + 1;
    v_hist_.assign(static_cast<size_t>(n) * hist_len_, platoon.v0_mps);
  } else {
    brake_step_.assign(n, -1);
    v_now_.assign(n, platoon.v0_mps);
    v_prev_.assign(n, platoon.v0_mps);
  }
}

void HvDriver::Sense(int k, const double* v_mps, const double* a_mps2) {
  const int n = platoon_->n;
  if (delayed_) {
    const int slot = k % hist_len_;
    double* const v_hist = v_hist_.data();
    for (int i = 0; i < n; ++i) {
      v_hist[static_cast<size_t>(i) * hist_len_ + slot] = v_mps[i];
    }
    return;
  }
  int* const brake_step = brake_step_.data();
  for (int i = 0; i < n; ++i) {
    if (brake_step[i] < 0 && a_mps2[i] < brake_light_mps2_) brake_step[i] = k;
  }
  v_prev_.swap(v_now_);
  std::copy_n(v_mps, n, v_now_.data());
}

void HvDriver::Decide(int k, std::span<const int> hvs, double* a_des) const {
  const Platoon& p = *platoon_;
  const double* const alpha = p.sensitivity_per_s.data();
  const int* const reaction_steps = reaction_steps_.data();
  if (delayed_) {
    // Eq. (1) with delta t = RT_i (docs/model.md section 4, option "delayed").
    const double* const v_hist = v_hist_.data();
    for (int i : hvs) {
      const int back = k - reaction_steps[i];
      const double vp =
          back < 0 ? p.v0_mps
                   : v_hist[static_cast<size_t>(i - 1) * hist_len_ +
                            back % hist_len_];
      const double vi =
          back < 0
              ? p.v0_mps
              : v_hist[static_cast<size_t>(i) * hist_len_ + back % hist_len_];
      a_des[i] = HvDesiredAccel(alpha[i], vp, vi);
    }
    return;
  }
  const int* const brake_step = brake_step_.data();
  const double* const v_prev = v_prev_.data();
  for (int i : hvs) {
    const int lights = brake_step[i - 1];
    const bool reacting = lights >= 0 && k >= lights + reaction_steps[i];
    a_des[i] = reacting ? HvDesiredAccel(alpha[i], v_prev[i - 1], v_prev[i])
                        : 0.0;
  }
}

}  // namespace simcore
