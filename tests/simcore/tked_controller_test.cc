// The TKED controller and TKED in the simulator (docs/model.md section 5,
// docs/tked.md): the controller's first reaction, MPR 0, determinism and the
// statistical targets.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "controller.h"
#include "simcore/simulation.h"
#include "simcore/stats.h"
#include "test_platoons.h"

namespace simcore {
namespace {

using testing::CarSpec;
using testing::MakePlatoon;

// Two cars: the lead brakes at D_1 = 6 from 28 m/s; car 2 follows 40 m behind.
Platoon LeadAndOne() {
  std::vector<CarSpec> cars(2);
  cars[0].max_decel_mps2 = 6.0;
  cars[1].max_decel_mps2 = 5.0;
  cars[1].gap_m = 40.0;
  cars[1].reaction_time_s = 1.1;
  return MakePlatoon(28.0, cars);
}

int FirstBrakingStep(const std::vector<TraceSample>& trace, int car, int n) {
  for (size_t k = 1; k < trace.size() / n; ++k) {
    if (trace[k * n + car - 1].a_des_mps2 < 0.0) return static_cast<int>(k) - 1;
  }
  return -1;
}

TEST(TkedControllerTest, IcvBrakesBeforeAnHvWouldAndStaysWithinBounds) {
  Params params;
  const Platoon p = LeadAndOne();
  Simulator sim(params);
  IterationRecord icv_rec, hv_rec;
  std::vector<TraceSample> icv_trace, hv_trace;
  sim.RunPlatoon(Algorithm::kTKED, p, 1, 0, &icv_rec, &icv_trace);
  sim.RunPlatoon(Algorithm::kTKED, p, 0, 0, &hv_rec, &hv_trace);
  const int icv_start = FirstBrakingStep(icv_trace, 2, 2);
  const int hv_start = FirstBrakingStep(hv_trace, 2, 2);
  ASSERT_GE(icv_start, 0);
  ASSERT_GE(hv_start, 0);
  // The HV waits for the brake lights (step 1) plus ceil(1.1 / 0.1) = 11 steps.
  EXPECT_EQ(hv_start, 12);
  EXPECT_LE(icv_start, 2);  // the lead's a(1) = -1.2 is sensed without delay
  EXPECT_EQ(icv_rec.crashes, 0);
  EXPECT_GT(icv_rec.solver_solves, 0);
  EXPECT_EQ(icv_rec.solver_fallbacks, 0);
  EXPECT_GT(icv_rec.solver_evaluations, icv_rec.solver_solves);

  // The controller's own a_des (before the simulator's clamp) along the ICV
  // run.
  std::unique_ptr<Controller> tked = MakeController(Algorithm::kTKED, params);
  const std::vector<VehicleType> types = p.Types(1);
  const std::vector<int> icvs = {1};
  std::vector<double> x(2), v(2), a(2), a_des(2);
  StepView view;
  view.n = 2;
  view.x_m = x.data();
  view.v_mps = v.data();
  view.a_mps2 = a.data();
  view.type = types.data();
  view.platoon = &p;
  bool began = false;
  for (size_t k = 0; k + 1 < icv_trace.size() / 2; ++k) {
    for (int i = 0; i < 2; ++i) {
      x[i] = icv_trace[k * 2 + i].x_m;
      v[i] = icv_trace[k * 2 + i].v_mps;
      a[i] = icv_trace[k * 2 + i].a_mps2;
    }
    view.step = static_cast<int>(k);
    if (!began) tked->BeginIteration(view, icvs);
    began = true;
    tked->Decide(view, icvs, a_des.data());
    EXPECT_GE(a_des[1], -p.max_decel_mps2[1]) << k;
    EXPECT_LE(a_des[1], params.kinematics.a_max_mps2) << k;
    // Replaying the recorded states reproduces the recorded decisions.
    EXPECT_EQ(a_des[1], icv_trace[(k + 1) * 2 + 1].a_des_mps2) << k;
  }
}

void ExpectSameRecord(const IterationRecord& a, const IterationRecord& b) {
  EXPECT_EQ(a.layout, b.layout);
  EXPECT_EQ(a.crashes, b.crashes);
  EXPECT_EQ(a.energy_loss_j, b.energy_loss_j);
  EXPECT_EQ(a.min_gap_m, b.min_gap_m);
  EXPECT_EQ(a.min_ttc_s, b.min_ttc_s);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_EQ(a.solver_solves, b.solver_solves);
  EXPECT_EQ(a.solver_fallbacks, b.solver_fallbacks);
  EXPECT_EQ(a.solver_evaluations, b.solver_evaluations);
  ASSERT_EQ(a.crash_records.size(), b.crash_records.size());
  for (size_t c = 0; c < a.crash_records.size(); ++c) {
    EXPECT_EQ(a.crash_records[c].car, b.crash_records[c].car);
    EXPECT_EQ(a.crash_records[c].time_s, b.crash_records[c].time_s);
    EXPECT_EQ(a.crash_records[c].impact_speed_mps,
              b.crash_records[c].impact_speed_mps);
    EXPECT_EQ(a.crash_records[c].energy_loss_j,
              b.crash_records[c].energy_loss_j);
  }
}

TEST(TkedSimulationTest, MprZeroIsTheAllHvPlatoonOfSd) {
  Params params;
  Simulator sim(params);
  IterationRecord tked, sd;
  for (uint64_t it = 0; it < 100; ++it) {
    sim.Run(Algorithm::kTKED, 0.0, 42, it, &tked);
    sim.Run(Algorithm::kSD, 0.0, 42, it, &sd);
    ExpectSameRecord(tked, sd);
    EXPECT_EQ(tked.layout, "HHHHHHHHHH");
    EXPECT_EQ(tked.solver_solves, 0);
  }
}

TEST(TkedSimulationTest, RecordsDoNotDependOnThreadsOrHistory) {
  Params params;
  const int n = 8;
  // One simulator, iterations in order.
  std::vector<IterationRecord> serial(n), parallel(n);
  {
    Simulator sim(params);
    for (int it = 0; it < n; ++it)
      sim.Run(Algorithm::kTKED, 0.6, 5, it, &serial[it]);
  }
  // Two threads, each its own simulator, iterations interleaved and in reverse.
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      Simulator sim(params);
      for (int it = n - 1 - t; it >= 0; it -= 2) {
        sim.Run(Algorithm::kTKED, 0.6, 5, it, &parallel[it]);
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (int it = 0; it < n; ++it) {
    SCOPED_TRACE(it);
    ExpectSameRecord(serial[it], parallel[it]);
    EXPECT_GT(serial[it].solver_solves, 0);
  }
}

// The statistical targets of issue 3 with the default parameters. The sanitizer
// build (10x slower) runs a short version: it checks memory, not the model.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kIterations = 60;
constexpr bool kFullStatistics = false;
#else
constexpr int kIterations = 1000;
constexpr bool kFullStatistics = true;
#endif

// Runs `n` iterations of TKED at `mpr` on two threads (each its own simulator)
// and aggregates them in iteration order.
SummaryPoint RunTkedPoint(double mpr, int n, uint64_t seed = 2024) {
  Params params;
  std::vector<IterationRecord> records(n);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      Simulator sim(params);
      for (int it = t; it < n; it += 2) {
        sim.Run(Algorithm::kTKED, mpr, seed, static_cast<uint64_t>(it),
                &records[it]);
      }
    });
  }
  for (std::thread& th : threads) th.join();
  PointAggregator agg(params, Algorithm::kTKED, mpr);
  for (const IterationRecord& r : records) agg.Add(r);
  return agg.Finish();
}

TEST(TkedShapeTest, AtMprOneAtMostTwoPerMilleOfPairsCrash) {
  const SummaryPoint s = RunTkedPoint(1.0, kIterations);
  EXPECT_LE(s.crash_rate, 0.002) << s.crashes << " crashes";
  // Fallbacks are counted and rare (target: <= 0.1 % of solves).
  EXPECT_LE(s.solver_fallbacks, s.solver_solves / 1000 + 1);
}

// docs/model.md section 9: with TKED, crashes fall from the front to the back
// of the platoon at every MPR. 1000 iterations: car 2's Wilson interval is
// ~0.03 wide.
class TkedFrontToBackTest : public ::testing::TestWithParam<double> {};

TEST_P(TkedFrontToBackTest, CrashProbabilityFallsFromFrontToBack) {
  const SummaryPoint s = RunTkedPoint(GetParam(), kIterations);
  if (!kFullStatistics) GTEST_SKIP() << "statistics need the optimised build";
  const auto& c = s.by_car;  // cars 2..11
  // The back half (cars 7..11) crashes less than the front half (cars 2..6) by
  // more than two standard deviations of the difference of two counts.
  double front = 0.0, back = 0.0;
  for (int i = 0; i < 5; ++i) front += static_cast<double>(c[i].crashes);
  for (int i = 5; i < 10; ++i) back += static_cast<double>(c[i].crashes);
  EXPECT_GT(front - back, 2.0 * std::sqrt(front + back))
      << "front " << front << ", back " << back;
  // Car 2 is the most endangered car and clearly more so than car 11.
  for (const CarStats& car : c)
    EXPECT_LE(car.probability, c[0].probability) << car.car;
  EXPECT_LT(c[9].ci95.hi, c[0].ci95.lo) << "car 11 vs car 2";
}

// MPR 0.8 holds since the brake lights follow the command and TKED predicts
// its HV neighbours with the HV model (docs/reproduction.md): under the former
// reading (hv.brake_lights = actual, tked.hv_prediction = open_loop) an ICV
// with an HV behind braked too gently to light up, the HV never reacted and
// the profile was flat (front 309 vs back 298 crashes with this seed).
INSTANTIATE_TEST_SUITE_P(Mpr, TkedFrontToBackTest,
                         ::testing::Values(0.2, 0.5, 0.8));

}  // namespace
}  // namespace simcore
