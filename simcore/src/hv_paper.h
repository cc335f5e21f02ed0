// The paper's human driver (hv.model = paper; docs/model.md section 4) as
// pure per-lane functions: the stimulus-response rule of eq. (1),
// a_des = alpha_i (v_{i-1} - v_i), its two reaction readings (hv.reaction),
// the two brake-light readings (hv.brake_lights) and the looming cue. The
// simulator's drivers (hv_driver.h) and TKED's prediction of its HV
// neighbours (tked_problem.cc) call these same functions. State (a lane's
// light and clock steps, the delayed reading's speed history) is the
// caller's, passed in explicitly.
#ifndef SIMCORE_SRC_HV_PAPER_H_
#define SIMCORE_SRC_HV_PAPER_H_

#include <cmath>

#include "simcore/models.h"
#include "simcore/params.h"

namespace simcore::hv_paper {

// ceil(RT / dt) in steps, with a tolerance so that an exact multiple of dt
// (0.3 / 0.1 = 2.9999999999999996) is not rounded up.
inline int ReactionSteps(double reaction_time_s, double dt_s) {
  return static_cast<int>(std::ceil(reaction_time_s / dt_s - 1e-9));
}

// The width the looming cue assumes for every car's rear [m].
inline constexpr double kLoomingWidthM = 1.8;

// The model-wide readings, from Params.
struct Settings {
  bool delayed = false;            // hv.reaction = delayed
  bool commanded_lights = true;    // hv.brake_lights = commanded
  double brake_light_mps2 = -0.5;  // lights on when a < this (= -threshold)
  double looming_radps = 0.0;      // 0: off
};
inline Settings SettingsOf(const Params& params) {
  Settings s;
  s.delayed = params.hv.reaction == HvReaction::kDelayed;
  s.commanded_lights = params.hv.brake_lights == BrakeLights::kCommanded;
  s.brake_light_mps2 = -params.hv.brake_light_threshold_mps2;
  s.looming_radps = params.hv.looming_threshold_radps;
  return s;
}

// A car's brake lights at the start of a step: on below the threshold of its
// actual acceleration, or (commanded) when the previous step's a_des < 0.
inline bool BrakeLightsOn(const Settings& s, double a_mps2,
                          double a_des_prev_mps2) {
  return s.commanded_lights ? a_des_prev_mps2 < 0.0
                            : a_mps2 < s.brake_light_mps2;
}

// The looming cue: the predecessor's image expands faster than the
// threshold (W dv / s^2; a closed gap always counts while closing).
inline bool Looming(const Settings& s, double gap_m, double closing_mps) {
  return s.looming_radps > 0.0 && closing_mps > 0.0 &&
         (gap_m <= 0.0 ||
          kLoomingWidthM * closing_mps > s.looming_radps * gap_m * gap_m);
}

// One lane's state under the onset reading: -1 while not yet.
struct LaneState {
  int brake_step = -1;  // k_brake(i): the first step its lights were on
  int cue_step = -1;    // the start of its driver's reaction clock
};

// The sense stage of lane i at step k, given its predecessor's light step
// (updated first, front to back): the clock starts at the predecessor's
// lights, or at the looming cue (front bumper positions, the predecessor's
// length, both speeds; the gap is computed only when the cue is on).
inline void SenseCue(const Settings& s, int k, int pred_brake_step,
                     double pred_x_m, double x_m, double pred_length_m,
                     double pred_v_mps, double v_mps, LaneState* lane) {
  if (lane->cue_step >= 0) return;
  if (pred_brake_step >= 0) {
    lane->cue_step = pred_brake_step;
  } else if (s.looming_radps > 0.0 &&
             Looming(s, BumperGap(pred_x_m, x_m, pred_length_m),
                     v_mps - pred_v_mps)) {
    lane->cue_step = k;
  }
}

// What HV i perceives at step k: whether it reacts (onset reading: its clock
// started and RT_i has run; delayed reading: always) and the two speeds of
// eq. (1) as it perceives them (onset: one step back; delayed: RT_i back).
struct LaneView {
  bool reacting = false;
  double v_pred_mps = 0.0;
  double v_mps = 0.0;
};

// Onset reading: reacting from step cue_step + reaction_steps on.
inline bool Reacting(int k, int cue_step, int reaction_steps) {
  return cue_step >= 0 && k >= cue_step + reaction_steps;
}

// The command of eq. (1), before the clamp: 0 until the driver reacts.
inline double Command(double alpha_per_s, const LaneView& lane) {
  return lane.reacting
             ? HvDesiredAccel(alpha_per_s, lane.v_pred_mps, lane.v_mps)
             : 0.0;
}

}  // namespace simcore::hv_paper

#endif  // SIMCORE_SRC_HV_PAPER_H_
