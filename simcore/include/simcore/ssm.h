// The surrogate safety measures of docs/model.md section 7b, as plain functions
// of one follower pair (a lane: the follower and its predecessor) and a small
// accumulator, so that the scalar step loop and a batched engine call the same
// code. Nothing here changes the trajectory.
//
// Per pair and step (the state after the step, as min_ttc_s):
//   TTC   = s / dv                       (dv = v_f - v_p > 0, s = max(gap, 0))
//   TET  += dt           when TTC <= TTC*        (Minderhoud & Bovy 2001)
//   TIT  += (TTC* - TTC) dt  when TTC <= TTC*    (Minderhoud & Bovy 2001)
//   DRAC  = dv^2 / (2 s)                 (dv > 0, s > 0; Cooper & Ferguson
//   1976) MTTC  = the first t > 0 with s = dv t + da t^2 / 2 (da = a_f - a_p;
//           Ozbay et al. 2008)
// Per crash: the delta-v of both cars from the impulse with restitution e,
//   dv_front = (1 + e) m_rear / (m_front + m_rear) |v_rear - v_front|,
//   dv_rear  = (1 + e) m_front / (m_front + m_rear) |v_rear - v_front|,
// and the injury proxy P(dv) = 1 / (1 + (dv50 / dv)^k) of the larger one.
#ifndef SIMCORE_SSM_H_
#define SIMCORE_SSM_H_

#include <algorithm>
#include <cmath>
#include <limits>

#include "simcore/params.h"

namespace simcore {

inline constexpr double kNoMttc = std::numeric_limits<double>::infinity();

// One follower pair at one instant: what the measures read.
struct SsmLane {
  double gap_m = 0.0;        // bumper gap to the predecessor
  double v_mps = 0.0;        // the follower's speed
  double pred_v_mps = 0.0;   // the predecessor's speed
  double a_mps2 = 0.0;       // the follower's acceleration
  double pred_a_mps2 = 0.0;  // the predecessor's acceleration
};

// An iteration's measures so far (over every pair and step).
struct SsmAccumulator {
  double tet_s = 0.0;           // [s] time exposed, summed over the pairs
  double tit_s2 = 0.0;          // [s^2] time integrated
  double drac_max_mps2 = 0.0;   // [m/s^2] 0 when no pair ever closed in
  double mttc_min_s = kNoMttc;  // [s] +inf when no pair was on course to meet
};

// TTC of a pair closing at dv > 0 over gap s >= 0; +inf when not closing.
inline double TimeToCollision(double gap_m, double closing_mps) {
  if (!(closing_mps > 0.0)) return std::numeric_limits<double>::infinity();
  return std::max(gap_m, 0.0) / closing_mps;
}

// DRAC of a pair closing at dv > 0 over gap s > 0 (the follower's constant
// deceleration that matches the predecessor's speed just at contact, the
// predecessor holding its speed); 0 when not closing or at contact.
inline double DecelerationToAvoidCrash(double gap_m, double closing_mps) {
  if (!(closing_mps > 0.0) || !(gap_m > 0.0)) return 0.0;
  return closing_mps * closing_mps / (2.0 * gap_m);
}

// MTTC (Ozbay et al. 2008, eq. 3): the smallest t > 0 with
// gap = dv t + da t^2 / 2, both accelerations held; +inf when no such t
// (the pair is not on course to meet). At gap <= 0: 0 if closing.
inline double ModifiedTimeToCollision(double gap_m, double closing_mps,
                                      double closing_accel_mps2) {
  const double s = std::max(gap_m, 0.0);
  const double dv = closing_mps, da = closing_accel_mps2;
  if (s == 0.0) return dv > 0.0 ? 0.0 : kNoMttc;
  // Roots t = (-dv +- sqrt(dv^2 + 2 da s)) / da. The first positive one is
  // 2 s / (dv + sqrt(dv^2 + 2 da s)) (the same root without cancellation):
  // with da > 0 there is always one; with da < 0 only while dv > 0 and the
  // discriminant holds; with da = 0 it is s / dv.
  const double disc = dv * dv + 2.0 * da * s;
  if (disc < 0.0) return kNoMttc;  // decelerating apart before meeting
  const double denom = dv + std::sqrt(disc);
  if (!(denom > 0.0) || (da <= 0.0 && !(dv > 0.0))) return kNoMttc;
  return 2.0 * s / denom;
}

// Adds one pair's state after one step of dt to the accumulator: the same
// as taking TimeToCollision, DecelerationToAvoidCrash and
// ModifiedTimeToCollision of every lane, with the divisions and the square
// root left out where they cannot change the result (the hot path: every
// pair, every step). The tests are conservative by kSsmSlack, so a skipped
// value is never one that would have counted.
inline constexpr double kSsmSlack = 1e-9;
inline void SsmAddLane(const SsmParams& ssm, double dt_s, const SsmLane& lane,
                       SsmAccumulator* acc) {
  const double dv = lane.v_mps - lane.pred_v_mps;
  const double s = std::max(lane.gap_m, 0.0);
  if (dv > 0.0) {
    // TTC <= TTC*  <=>  s <= TTC* dv.
    if (s <= ssm.ttc_threshold_s * dv * (1.0 + kSsmSlack)) {
      const double ttc = s / dv;
      if (ttc <= ssm.ttc_threshold_s) {
        acc->tet_s += dt_s;
        acc->tit_s2 += (ssm.ttc_threshold_s - ttc) * dt_s;
      }
    }
    // DRAC > max  <=>  dv^2 > 2 gap max.
    if (lane.gap_m > 0.0 &&
        dv * dv >= 2.0 * lane.gap_m * acc->drac_max_mps2 * (1.0 - kSsmSlack)) {
      const double drac = DecelerationToAvoidCrash(lane.gap_m, dv);
      if (drac > acc->drac_max_mps2) acc->drac_max_mps2 = drac;
    }
  }
  const double da = lane.a_mps2 - lane.pred_a_mps2;
  if (!(dv > 0.0) && !(da > 0.0)) return;  // no MTTC (see above)
  const double m = acc->mttc_min_s;
  if (m < kNoMttc) {
    const double disc = dv * dv + 2.0 * da * s;
    if (disc < 0.0) return;  // no MTTC
    // t = 2 s / (dv + sqrt(disc)) < m  <=>  m sqrt(disc) > 2 s - m dv.
    const double q = 2.0 * s - m * dv;
    if (q >= 0.0 && m * m * disc <= q * q * (1.0 - kSsmSlack)) return;
  }
  const double mttc = ModifiedTimeToCollision(lane.gap_m, dv, da);
  if (mttc < acc->mttc_min_s) acc->mttc_min_s = mttc;
}

// The delta-v of the two cars of a crash: momentum conserved, the follower
// striking at impact_speed = v_rear - v_front > 0 with restitution e.
struct CrashDeltaV {
  double front_mps = 0.0;  // the struck car's change of speed
  double rear_mps = 0.0;   // the striking car's
};
inline CrashDeltaV ImpactDeltaV(double m_front_kg, double m_rear_kg,
                                double impact_speed_mps, double restitution) {
  const double j = (1.0 + restitution) * std::fabs(impact_speed_mps) /
                   (m_front_kg + m_rear_kg);  // impulse / (m_f m_r)
  return {j * m_rear_kg, j * m_front_kg};
}

// The injury proxy: P(dv) = 1 / (1 + (dv50 / dv)^k) (a log-logistic curve in
// dv; 0 at dv = 0, 1/2 at dv50). Integer k keeps it to + - * / (section 8).
double InjuryRisk(const SsmParams& ssm, double delta_v_mps);

}  // namespace simcore

#endif  // SIMCORE_SSM_H_
