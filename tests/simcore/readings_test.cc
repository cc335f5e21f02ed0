// The model readings that decide TKED (docs/reproduction.md): brake lights on a
// braking command, the looming cue, and TKED's model-based prediction of its HV
// neighbours (docs/tked.md section 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "hv_driver.h"
#include "simcore/models.h"
#include "simcore/simulation.h"
#include "test_platoons.h"
#include "tked_problem.h"

namespace simcore {
namespace {

using testing::CarSpec;
using testing::MakePlatoon;

const TraceSample& At(const std::vector<TraceSample>& trace, int n, int k,
                      int car) {
  return trace[static_cast<size_t>(k + 1) * n + (car - 1)];
}

// The first step at which car's a_des is not 0, or -1.
int FirstReaction(const std::vector<TraceSample>& trace, int n, int car) {
  for (int k = 0; static_cast<size_t>(k + 2) * n <= trace.size(); ++k) {
    if (At(trace, n, k, car).a_des_mps2 != 0.0) return k;
  }
  return -1;
}

TEST(BrakeLightsTest, CommandedLightsComeOnWithTheFirstBrakingCommand) {
  // A lead that brakes at only 2 m/s^2: a(1) = 0.2 * -2 = -0.4 is above the
  // -0.5 threshold, a(2) = -0.72 below. The HV reacts 3 steps (RT 0.25 s)
  // after the lights.
  CarSpec lead{1500, 4, 2.0};
  CarSpec hv{1500, 4, 6.0, 40.0, /*RT=*/0.25, /*alpha=*/1.0};
  Platoon p = MakePlatoon(25.0, {lead, hv});
  for (BrakeLights lights : {BrakeLights::kActual, BrakeLights::kCommanded}) {
    Params params;
    params.hv.brake_lights = lights;
    Simulator sim(params);
    IterationRecord rec;
    std::vector<TraceSample> trace;
    sim.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
    // Commanded: a_des(0) = -2 < 0 turns the lights on at k = 1; actual: the
    // acceleration at the start of step 2 is the first below -0.5.
    const int lights_on = lights == BrakeLights::kCommanded ? 1 : 2;
    EXPECT_EQ(FirstReaction(trace, 2, 2), lights_on + 3)
        << (lights == BrakeLights::kCommanded ? "commanded" : "actual");
  }
}

TEST(BrakeLightsTest, GentleBrakingNeverLightsUpUnderActualButDoesCommanded) {
  // The lead brakes at 0.4 m/s^2: its actual deceleration never exceeds the
  // threshold, so under `actual` the HV never starts eq. (1) before contact.
  CarSpec lead{1500, 4, 0.4};
  CarSpec hv{1500, 4, 6.0, 80.0, 1.0, 1.0};
  Platoon p = MakePlatoon(25.0, {lead, hv});
  Params params;
  params.hv.brake_lights = BrakeLights::kActual;
  params.vehicle.max_decel_mps2.min = 0.1;
  Simulator sim(params);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
  EXPECT_EQ(FirstReaction(trace, 2, 2), -1);
  params.hv.brake_lights = BrakeLights::kCommanded;
  Simulator commanded(params);
  trace.clear();
  commanded.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
  EXPECT_EQ(FirstReaction(trace, 2, 2), 1 + 10);  // RT 1.0 s = 10 steps
}

TEST(LoomingTest, ClockStartsWhenTheImageExpandsFasterThanTheThreshold) {
  // No lights (0.3 m/s^2 stays above the threshold under `actual`), so only
  // the looming cue can start the HV's clock: at the first step whose state
  // has W (v2 - v1) / s^2 > threshold, W = 1.8 m.
  CarSpec lead{1500, 4, 0.3};
  CarSpec hv{1500, 4, 6.0, 30.0, /*RT=*/0.5, 1.0};
  Platoon p = MakePlatoon(25.0, {lead, hv});
  Params params;
  params.hv.brake_lights = BrakeLights::kActual;
  params.hv.looming_threshold_radps = 0.003;
  Simulator sim(params);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
  int cue = -1;
  for (int k = 0; cue < 0 && k < 600; ++k) {
    const TraceSample& a = At(trace, 2, k - 1, 1);
    const TraceSample& b = At(trace, 2, k - 1, 2);
    const double closing = b.v_mps - a.v_mps;
    const double s = b.gap_m;
    if (closing > 0 && kLoomingWidthM * closing > 0.003 * s * s) cue = k;
  }
  ASSERT_GT(cue, 0);
  EXPECT_EQ(FirstReaction(trace, 2, 2), cue + 5);
  params.hv.looming_threshold_radps = 0.0;  // off: no reaction before contact
  Simulator off(params);
  trace.clear();
  off.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
  const int r = FirstReaction(trace, 2, 2);
  EXPECT_TRUE(r == -1 || r > cue + 5) << r;
}

// A state at step k = 20: lead (car 1) braking, ICV car 2, HV car 3.
struct ThreeCars {
  Platoon platoon =
      MakePlatoon(25.0, {CarSpec{1500, 4, 6.0}, CarSpec{1200, 4.5, 7.0, 20.0},
                         CarSpec{1800, 5, 6.5, 25.0}});
  std::vector<double> x, v{20.0, 24.0, 25.0}, a{-5.0, -1.0, 0.0},
      v_prev{20.5, 24.1, 25.0};
  std::vector<VehicleType> type{VehicleType::kLeader, VehicleType::kICV,
                                VehicleType::kHV};
  std::vector<int> brake_step{1, -1, -1}, cue_step{-1, 1, -1};
  StepView view;
  ThreeCars() {
    x = platoon.x0_m;
    view.step = 20;
    view.n = 3;
    view.x_m = x.data();
    view.v_mps = v.data();
    view.a_mps2 = a.data();
    view.v_prev_mps = v_prev.data();
    view.type = type.data();
    view.platoon = &platoon;
    view.brake_step = brake_step.data();
    view.cue_step = cue_step.data();
  }
};

TEST(TkedHvModelTest, PredictedHvIsTheHvModelsOwnTrajectory) {
  Params params;
  params.tked.hv_prediction = TkedHvPrediction::kHvModel;
  const int d = ReactionSteps(params.hv.reaction_time_s.mean, params.time.dt_s);
  ThreeCars s;
  s.cue_step[2] = s.view.step - 4;  // the HV's clock started 4 steps ago
  TkedProblem problem(params);
  const std::vector<int> group{1};
  problem.Build(s.view, group);
  const int onset = d - 4;
  ASSERT_EQ(problem.PredictedOnset(2), onset);
  // A known braking profile of the ICV: -3, -1, -4, 0.5 m/s^2 per block.
  const std::vector<double> z{-3.0, -1.0, -4.0, 0.5};
  const std::vector<double> hv = problem.PredictedSpeeds(z.data(), 2);
  // The same steps with the simulator's own functions: eq. (13) for both cars
  // (Integrate), eq. (1) one step back for the HV (HvDesiredAccel) from the
  // onset, with the population-mean sensitivity, clamped as in the simulator.
  CarState icv{s.x[1], s.v[1], s.a[1]}, car{s.x[2], s.v[2], s.a[2]};
  double icv_prev = s.v_prev[1], hv_prev = s.v_prev[2];
  const double alpha = params.hv.sensitivity_per_s.mean;
  for (int j = 0; j < problem.horizon_steps(); ++j) {
    int b = 0;
    while (j >= problem.block_start(b + 1)) ++b;
    const double a_des =
        j >= onset ? std::clamp(HvDesiredAccel(alpha, icv_prev, hv_prev), -6.5,
                                params.kinematics.a_max_mps2)
                   : 0.0;
    icv_prev = icv.v_mps;
    hv_prev = car.v_mps;
    Integrate(params.time.dt_s, params.kinematics.tau_s, z[b], &icv);
    Integrate(params.time.dt_s, params.kinematics.tau_s, a_des, &car);
    EXPECT_NEAR(hv[j + 1], car.v_mps, 1e-12) << "step " << j + 1;
  }
  // Under open_loop the HV keeps its current acceleration (0): its speed.
  params.tked.hv_prediction = TkedHvPrediction::kOpenLoop;
  TkedProblem open(params);
  open.Build(s.view, group);
  EXPECT_EQ(open.PredictedOnset(2), -1);
  EXPECT_EQ(open.PredictedSpeeds(z.data(), 2).back(), s.v[2]);
}

TEST(TkedHvModelTest, OnsetNotYetCuedComesFromThePreviousPlansLights) {
  Params params;
  params.tked.hv_prediction = TkedHvPrediction::kHvModel;
  params.hv.brake_lights = BrakeLights::kCommanded;
  const int d = ReactionSteps(params.hv.reaction_time_s.mean, params.time.dt_s);
  ThreeCars s;
  TkedProblem problem(params);
  const std::vector<int> group{1};
  // The warm start coasts for one block (5 steps), then brakes: lights at the
  // step after the first braking command, the HV d steps later.
  const std::vector<double> warm{0.0, -2.0, -2.0, -2.0};
  problem.Build(s.view, group, warm.data());
  EXPECT_EQ(problem.PredictedOnset(2), 5 + 1 + d);
  // Not braking in the warm start: no onset within the horizon.
  const std::vector<double> coast{0.0, 0.0, 0.5, 0.0};
  problem.Build(s.view, group, coast.data());
  EXPECT_EQ(problem.PredictedOnset(2), problem.horizon_steps() + 1);
}

TEST(TkedHvModelTest, GradientThroughThePredictedHvMatchesFiniteDifferences) {
  Params params;
  params.tked.hv_prediction = TkedHvPrediction::kHvModel;
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 100; ++trial) {
    ThreeCars s;
    s.v = {8 + 20 * u01(gen), 8 + 20 * u01(gen), 8 + 20 * u01(gen)};
    s.v_prev = {s.v[0] + u01(gen), s.v[1] + u01(gen), s.v[2] + u01(gen)};
    s.a = {-5.0 * u01(gen), -4.0 * u01(gen), -4.0 * u01(gen)};
    s.x[1] = s.x[0] - 4.0 - (2 + 20 * u01(gen));
    s.x[2] = s.x[1] - 4.5 - (2 + 20 * u01(gen));
    s.cue_step[2] = 20 - static_cast<int>(20 * u01(gen));  // onset 0..11
    TkedProblem problem(params);
    const std::vector<int> group{1};
    problem.Build(s.view, group);
    std::vector<double> lo, hi;
    problem.Bounds(&lo, &hi);
    const int dim = problem.dimension();
    std::vector<double> z(dim), grad(dim);
    for (int k = 0; k < dim; ++k) z[k] = lo[k] + (hi[k] - lo[k]) * u01(gen);
    problem.Cost(z.data(), grad.data());
    double diff2 = 0.0, norm2 = 0.0;
    for (int k = 0; k < dim; ++k) {
      const double h = 1e-6;
      std::vector<double> zp = z, zm = z;
      zp[k] += h;
      zm[k] -= h;
      const double fd = (problem.Cost(zp.data(), nullptr) -
                         problem.Cost(zm.data(), nullptr)) /
                        (2.0 * h);
      diff2 += (fd - grad[k]) * (fd - grad[k]);
      norm2 += grad[k] * grad[k];
    }
    if (norm2 == 0.0) continue;
    EXPECT_LT(std::sqrt(diff2 / norm2), 1e-5) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

}  // namespace
}  // namespace simcore
