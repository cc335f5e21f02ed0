// The drivers of hv.model = paper (docs/model.md section 4): the HVs of one
// simulator under the stimulus-response model, whose rules are the pure
// per-lane functions of hv_paper.h; this class holds their state. The
// reaction time RT_i is read one of two ways (hv.reaction):
//  - onset: RT_i delays the start of eq. (1). HV i reacts from step
//    k_brake(i - 1) + ceil(RT_i / dt) on, k_brake(i - 1) being the first step
//    at whose start its predecessor's brake lights were on; until then
//    a_des = 0. Once reacting, both speeds are taken one step back. The
//    lights come on below an actual deceleration or on a braking command
//    (hv.brake_lights); with hv.looming_threshold_radps > 0 the clock also
//    starts when the predecessor's image expands faster than the threshold.
//  - delayed: eq. (1) with delta t = RT_i from step 0 on: both speeds
//    ceil(RT_i / dt) steps back (v0 before step 0); brake lights play no part.
#ifndef SIMCORE_SRC_HV_DRIVER_H_
#define SIMCORE_SRC_HV_DRIVER_H_

#include <algorithm>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "driver.h"
#include "hv_paper.h"
#include "simcore/models.h"
#include "simcore/params.h"
#include "simcore/platoon.h"

namespace simcore {

using hv_paper::kLoomingWidthM;
using hv_paper::ReactionSteps;

// BeginIteration sizes the buffers once per iteration; Sense and Decide
// allocate nothing.
class PaperDriver final : public Driver {
 public:
  explicit PaperDriver(const Params& params);

  void BeginIteration(const Platoon& platoon) override;
  // Every car's brake lights, the HVs' cues and the speeds of step k.
  void Sense(int k, const double* x_m, const double* v_mps,
             const double* a_mps2, const double* a_des_prev) override;
  // Eq. (1) for each HV (hv_paper::Command).
  void Decide(int k, std::span<const int> hvs, double* a_des) override;

  // Onset reading: the lanes' light and clock steps; -1 throughout under the
  // delayed reading.
  const int* brake_steps() const override { return brake_step_.data(); }
  const int* cue_steps() const override { return cue_step_.data(); }

 private:
  const double dt_s_;
  const hv_paper::Settings settings_;
  const Platoon* platoon_ = nullptr;
  std::vector<int> reaction_steps_;  // ReactionSteps(RT_i) (0 for car 1)
  // Onset reading: per lane, hv_paper::LaneState as two arrays (the ICVs'
  // view reads them as such).
  std::vector<int> brake_step_;  // k_brake(i), -1 while the lights are off
  std::vector<int> cue_step_;    // start of car i's reaction clock, -1 until
  std::vector<double> v_now_;    // speeds of the step last sensed
  std::vector<double> v_prev_;   // speeds of the step before it (v0 at k = 0)
  // Delayed reading: per car, a ring of its last hist_len_ speeds
  // (n x hist_len_).
  std::vector<double> v_hist_;
  int hist_len_ = 1;
};

std::unique_ptr<Driver> MakePaperDriver(const Params& params);

// Sense and Decide run every step: inline, so that the per-lane functions
// join their loops.

inline void PaperDriver::Sense(int k, const double* x_m, const double* v_mps,
                               const double* a_mps2, const double* a_des_prev) {
  const int n = platoon_->n;
  if (settings_.delayed) {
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
    if (brake_step[i] < 0 &&
        hv_paper::BrakeLightsOn(settings_, a_mps2[i], a_des_prev[i]))
      brake_step[i] = k;
  }
  const double* const length = platoon_->length_m.data();
  for (int i = 1; i < n; ++i) {
    if (cue_step[i] >= 0) continue;
    hv_paper::LaneState lane{brake_step[i], cue_step[i]};
    hv_paper::SenseCue(settings_, k, brake_step[i - 1], x_m[i - 1], x_m[i],
                       length[i - 1], v_mps[i - 1], v_mps[i], &lane);
    cue_step[i] = lane.cue_step;
  }
  v_prev_.swap(v_now_);
  std::copy_n(v_mps, n, v_now_.data());
}

inline void PaperDriver::Decide(int k, std::span<const int> hvs,
                                double* a_des) {
  const Platoon& p = *platoon_;
  const double* const alpha = p.sensitivity_per_s.data();
  const int* const reaction_steps = reaction_steps_.data();
  if (settings_.delayed) {
    // Eq. (1) with delta t = RT_i (docs/model.md section 4, option "delayed").
    const double* const v_hist = v_hist_.data();
    for (int i : hvs) {
      const int back = k - reaction_steps[i];
      hv_paper::LaneView lane;
      lane.reacting = true;
      lane.v_pred_mps = back < 0
                            ? p.v0_mps
                            : v_hist[static_cast<size_t>(i - 1) * hist_len_ +
                                     back % hist_len_];
      lane.v_mps =
          back < 0
              ? p.v0_mps
              : v_hist[static_cast<size_t>(i) * hist_len_ + back % hist_len_];
      a_des[i] = hv_paper::Command(alpha[i], lane);
    }
    return;
  }
  const int* const cue_step = cue_step_.data();
  const double* const v_prev = v_prev_.data();
  for (int i : hvs) {
    hv_paper::LaneView lane;
    lane.reacting = hv_paper::Reacting(k, cue_step[i], reaction_steps[i]);
    lane.v_pred_mps = v_prev[i - 1];
    lane.v_mps = v_prev[i];
    a_des[i] = hv_paper::Command(alpha[i], lane);
  }
}

}  // namespace simcore

#endif  // SIMCORE_SRC_HV_DRIVER_H_
