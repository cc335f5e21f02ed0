// The human driver (docs/model.md section 4): the stimulus-response rule of
// eq. (1), a_des = alpha_i (v_{i-1} - v_i), with the reaction time RT_i read
// one of two ways (hv.reaction):
//  - onset: RT_i delays the start of eq. (1). HV i reacts from step
//    k_brake(i - 1) + ceil(RT_i / dt) on, k_brake(i - 1) being the first step
//    at whose start its predecessor's brake lights were on; until then
//    a_des = 0. Once reacting, both speeds are taken one step back. The
//    lights come on below an actual deceleration or on a braking command
//    (hv.brake_lights); with hv.looming_threshold_radps > 0 the clock also
//    starts when the predecessor's image expands faster than the threshold.
//  - delayed: eq. (1) with delta t = RT_i from step 0 on: both speeds
//    ceil(RT_i / dt) steps back (v0 before step 0); brake lights play no part.
// The simulator calls Sense at the start of every step and then Decide.
#ifndef SIMCORE_SRC_HV_DRIVER_H_
#define SIMCORE_SRC_HV_DRIVER_H_

#include <algorithm>
#include <cstddef>
#include <span>
#include <vector>

#include "simcore/models.h"
#include "simcore/params.h"
#include "simcore/platoon.h"

namespace simcore {

// ceil(RT / dt) in steps, with a tolerance so that an exact multiple of dt
// (0.3 / 0.1 = 2.9999999999999996) is not rounded up.
int ReactionSteps(double reaction_time_s, double dt_s);

// The HV drivers of one simulator. BeginIteration sizes the buffers once per
// iteration; Sense and Decide allocate nothing.
class HvDriver {
 public:
  explicit HvDriver(const Params& params);

  // Before step 0 of an iteration on `platoon` (every car at v0, a = 0);
  // `platoon` outlives the iteration.
  void BeginIteration(const Platoon& platoon);

  // The start of step k: every car's brake lights (on from the first step at
  // which a < -hv.brake_light_threshold_mps2, or, when commanded, at which the
  // previous step's a_des < 0), the HVs' cues and the speeds of step k.
  void Sense(int k, const double* x_m, const double* v_mps,
             const double* a_mps2, const double* a_des_prev);

  // Per car: the step its lights came on / its reaction clock started, -1
  // while not (onset reading; -1 throughout under the delayed reading).
  const int* brake_steps() const { return brake_step_.data(); }
  const int* cue_steps() const { return cue_step_.data(); }

  // Writes a_des[i] of step k, eq. (1) before the simulator's clamp, for each
  // HV index i in `hvs` (0-based car indices).
  void Decide(int k, std::span<const int> hvs, double* a_des) const;

 private:
  const double dt_s_;
  const bool delayed_;
  const double brake_light_mps2_;  // lights on when a < this (= -threshold)
  const bool commanded_lights_;
  const double looming_radps_;  // 0: off
  const Platoon* platoon_ = nullptr;
  std::vector<int> reaction_steps_;  // ReactionSteps(RT_i) (0 for car 1)
  // Onset reading.
  std::vector<int> brake_step_;  // k_brake(i), -1 while the lights are off
  std::vector<int> cue_step_;    // start of car i's reaction clock, -1 until
  std::vector<double> v_now_;    // speeds of the step last sensed
  std::vector<double> v_prev_;   // speeds of the step before it (v0 at k = 0)
  // Delayed reading: per car, a ring of its last hist_len_ speeds
  // (n x hist_len_).
  std::vector<double> v_hist_;
  int hist_len_ = 1;
};

// Sense and Decide run every step: inline, so that they join the step loop.

// The width the looming cue assumes for every car's rear [m].
inline constexpr double kLoomingWidthM = 1.8;

inline void HvDriver::Sense(int k, const double* x_m, const double* v_mps,
                            const double* a_mps2, const double* a_des_prev) {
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
  int* const cue_step = cue_step_.data();
  for (int i = 0; i < n; ++i) {
    const bool on =
        commanded_lights_ ? a_des_prev[i] < 0.0 : a_mps2[i] < brake_light_mps2_;
    if (brake_step[i] < 0 && on) brake_step[i] = k;
  }
  const double* const length = platoon_->length_m.data();
  for (int i = 1; i < n; ++i) {
    if (cue_step[i] >= 0) continue;
    if (brake_step[i - 1] >= 0) {
      cue_step[i] = brake_step[i - 1];
    } else if (looming_radps_ > 0.0) {
      // Angular expansion of the predecessor's image: W dv / s^2.
      const double closing = v_mps[i] - v_mps[i - 1];
      const double s = BumperGap(x_m[i - 1], x_m[i], length[i - 1]);
      if (closing > 0.0 &&
          (s <= 0.0 || kLoomingWidthM * closing > looming_radps_ * s * s))
        cue_step[i] = k;
    }
  }
  v_prev_.swap(v_now_);
  std::copy_n(v_mps, n, v_now_.data());
}

inline void HvDriver::Decide(int k, std::span<const int> hvs,
                             double* a_des) const {
  const Platoon& p = *platoon_;
  const double* const alpha = p.sensitivity_per_s.data();
  const int* const reaction_steps = reaction_steps_.data();
  if (delayed_) {
    // Eq. (1) with delta t = RT_i (docs/model.md section 4, option "delayed").
    const double* const v_hist = v_hist_.data();
    for (int i : hvs) {
      const int back = k - reaction_steps[i];
      const double vp = back < 0
                            ? p.v0_mps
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
  const int* const cue_step = cue_step_.data();
  const double* const v_prev = v_prev_.data();
  for (int i : hvs) {
    const int cue = cue_step[i];
    const bool reacting = cue >= 0 && k >= cue + reaction_steps[i];
    a_des[i] =
        reacting ? HvDesiredAccel(alpha[i], v_prev[i - 1], v_prev[i]) : 0.0;
  }
}

}  // namespace simcore

#endif  // SIMCORE_SRC_HV_DRIVER_H_
