// The step pipeline on hand-built platoons: the HV onset rule of eq. (1), DB's
// V2V timing, the two recording rules, common random numbers.
#include "simcore/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "test_platoons.h"

namespace simcore {
namespace {

using testing::CarSpec;
using testing::MakePlatoon;

// The sample of car `car` (1-based) after step k (k = -1: the initial state).
const TraceSample& At(const std::vector<TraceSample>& trace, int n, int k,
                      int car) {
  return trace[static_cast<size_t>(k + 1) * n + (car - 1)];
}

TEST(HvOnsetTest, WaitsReactionTimeAfterBrakeLightsThenEq1) {
  Params params;
  CarSpec lead{1500, 4, 5.0};
  CarSpec hv{1500, 4, 6.0, 40.0, /*RT=*/0.25, /*alpha=*/1.0};
  Platoon p = MakePlatoon(25.0, {lead, hv});
  Simulator sim(params);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
  // Lead: a(1) = 0.2 * -5 = -1 < -0.5, so its brake lights come on at k = 1.
  // HV: ceil(0.25 / 0.1 - 1e-9) = 3 steps later -> a_des = 0 for k < 4.
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(At(trace, 2, k, 2).a_des_mps2, 0.0) << k;
  // k = 4: alpha (v1(3) - v2(3)); v1(3) = 25 - 0.1 * (1 + 1.8) = 24.72, v2(3)
  // = 25.
  EXPECT_NEAR(At(trace, 2, 4, 2).a_des_mps2, 1.0 * (24.72 - 25.0), 1e-12);
  // k = 5 uses the speeds at step 4.
  const double v1_4 = At(trace, 2, 3, 1).v_mps, v2_4 = At(trace, 2, 3, 2).v_mps;
  EXPECT_NEAR(At(trace, 2, 5, 2).a_des_mps2, v1_4 - v2_4, 1e-12);
  EXPECT_EQ(At(trace, 2, 0, 1).a_des_mps2, -5.0);  // the lead brakes from k = 0
}

TEST(HvOnsetTest, ExactMultipleOfDtIsNotRoundedUp) {
  Params params;
  Platoon p = MakePlatoon(
      25.0, {CarSpec{1500, 4, 5.0}, CarSpec{1500, 4, 6.0, 40.0, 0.3, 1.0}});
  Simulator sim(params);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
  // RT = 0.3 s = 3 steps (0.3 / 0.1 = 2.9999999999999996 in binary).
  EXPECT_EQ(At(trace, 2, 3, 2).a_des_mps2, 0.0);
  EXPECT_NE(At(trace, 2, 4, 2).a_des_mps2, 0.0);
}

TEST(DbTest, BrakesFullyOnceTheLeadsMessageArrives) {
  Params params;  // comm_delay = 1 step
  Platoon p = MakePlatoon(
      25.0, {CarSpec{1500, 4, 5.0}, CarSpec{1500, 4, 7.0, 40.0}}, {2});
  Simulator sim(params);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.RunPlatoon(Algorithm::kDB, p, 1, 0, &rec, &trace);
  EXPECT_EQ(rec.layout, "I");
  EXPECT_EQ(At(trace, 2, 0, 2).a_des_mps2, 0.0);
  EXPECT_EQ(At(trace, 2, 1, 2).a_des_mps2, -7.0);
  EXPECT_EQ(At(trace, 2, 10, 2).a_des_mps2, -7.0);
  params.icv.comm_delay_steps = 3;
  Simulator sim3(params);
  trace.clear();
  sim3.RunPlatoon(Algorithm::kDB, p, 1, 0, &rec, &trace);
  EXPECT_EQ(At(trace, 2, 2, 2).a_des_mps2, 0.0);
  EXPECT_EQ(At(trace, 2, 3, 2).a_des_mps2, -7.0);
}

TEST(CrashRecordingTest, FirstContactRecordedAtStrikingCar) {
  Params params;
  // The HV reacts far too late on a 2 m gap: it hits the lead.
  Platoon p = MakePlatoon(
      25.0, {CarSpec{1000, 4, 8.0}, CarSpec{2000, 5, 6.0, 2.0, 3.0, 1.0}});
  Simulator sim(params);
  IterationRecord rec;
  sim.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec);
  ASSERT_EQ(rec.crashes, 1);
  ASSERT_EQ(rec.crash_records.size(), 1u);
  const CrashRecord& c = rec.crash_records[0];
  EXPECT_EQ(c.car, 2);
  EXPECT_EQ(c.striker_type, VehicleType::kHV);
  EXPECT_EQ(c.struck_type, VehicleType::kLeader);
  EXPECT_GT(c.impact_speed_mps, 0.0);
  // C_R = 0: loss = mu dv^2 / 2 with mu = 1000 * 2000 / 3000.
  EXPECT_NEAR(c.energy_loss_j,
              0.5 * (2000.0 / 3.0) * c.impact_speed_mps * c.impact_speed_mps,
              1e-6 * c.energy_loss_j);
  EXPECT_DOUBLE_EQ(rec.energy_loss_j, c.energy_loss_j);
  EXPECT_GE(rec.contacts, rec.crashes);
  EXPECT_LE(rec.min_gap_m, params.crash.contact_gap_m);
}

TEST(CrashRecordingTest, PushedCarsContactWithItsPredecessorIsIgnored) {
  Params params;
  // Car 2 (DB ICV) brakes hard 3 m behind the lead; car 3 (an HV that reacts
  // after 3 s) is 1 m behind car 2 and hits it first; pushed, car 2 then hits
  // the lead. Only car 3's crash is recorded.
  Platoon p =
      MakePlatoon(25.0,
                  {CarSpec{1500, 4, 9.0}, CarSpec{1500, 4, 9.0, 3.0, 1.0, 1.0},
                   CarSpec{2500, 5, 6.0, 1.0, 3.0, 1.0}},
                  {2});
  Simulator sim(params);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.RunPlatoon(Algorithm::kDB, p, 1, 0, &rec, &trace);
  EXPECT_EQ(rec.layout, "IH");
  ASSERT_EQ(rec.crashes, 1);
  EXPECT_EQ(rec.crash_records[0].car, 3);
  bool car2_hit_lead = false;
  for (const TraceSample& s : trace) car2_hit_lead |= (s.car == 2 && s.crash);
  EXPECT_TRUE(car2_hit_lead) << "the scenario must make car 2 touch the lead";
  EXPECT_GT(rec.contacts, rec.crashes);
}

TEST(CrashRecordingTest, EachPairRecordedAtMostOnce) {
  Params params;
  Simulator sim(params);
  IterationRecord rec;
  int contacts = 0, crashes = 0;
  for (uint64_t it = 0; it < 300; ++it) {
    sim.Run(Algorithm::kSD, 0.0, 42, it, &rec);
    std::set<int> cars;
    for (const CrashRecord& c : rec.crash_records) {
      EXPECT_TRUE(cars.insert(c.car).second)
          << "iteration " << it << " car " << c.car;
      EXPECT_GE(c.car, 2);
      EXPECT_LE(c.car, 11);
      EXPECT_GT(c.energy_loss_j, 0.0);
    }
    EXPECT_EQ(static_cast<int>(rec.crash_records.size()), rec.crashes);
    contacts += rec.contacts;
    crashes += rec.crashes;
  }
  EXPECT_GT(crashes, 0);
  EXPECT_GT(contacts, crashes);  // later contacts happen and are not recorded
}

TEST(CommonRandomNumbersTest, SamePlatoonForEveryAlgorithmAndMpr) {
  Params params;
  Platoon a = DrawPlatoon(params, 42, 17), b = DrawPlatoon(params, 42, 17);
  EXPECT_EQ(a.mass_kg, b.mass_kg);
  EXPECT_EQ(a.icv_order, b.icv_order);
  Platoon c = DrawPlatoon(params, 42, 18);
  EXPECT_NE(a.mass_kg, c.mass_kg);
  Platoon d = DrawPlatoon(params, 43, 17);
  EXPECT_NE(a.mass_kg, d.mass_kg);

  // At MPR 0 every algorithm is the all-HV platoon: identical records.
  for (uint64_t it = 0; it < 50; ++it) {
    IterationRecord sd = RunIteration(params, Algorithm::kSD, 0.0, 42, it);
    for (Algorithm alg : {Algorithm::kDB, Algorithm::kSMC}) {
      IterationRecord r = RunIteration(params, alg, 0.0, 42, it);
      EXPECT_EQ(r.stream_seed, sd.stream_seed);
      EXPECT_EQ(r.crashes, sd.crashes);
      EXPECT_EQ(r.energy_loss_j, sd.energy_loss_j);
      EXPECT_EQ(r.min_gap_m, sd.min_gap_m);
      EXPECT_EQ(r.steps, sd.steps);
    }
  }
}

TEST(CommonRandomNumbersTest, IcvSetsNestAsMprGrows) {
  Params params;
  for (uint64_t it = 0; it < 100; ++it) {
    std::string previous(10, 'H');
    for (int k = 0; k <= 10; ++k) {
      IterationRecord r =
          RunIteration(params, Algorithm::kSD, k / 10.0, 42, it);
      EXPECT_EQ(std::count(r.layout.begin(), r.layout.end(), 'I'), k);
      for (size_t j = 0; j < previous.size(); ++j) {
        if (previous[j] == 'I') {
          EXPECT_EQ(r.layout[j], 'I') << "iteration " << it;
        }
      }
      previous = r.layout;
    }
  }
}

TEST(DrawTest, DrawsStayInsideTheirClamps) {
  Params params;
  for (uint64_t it = 0; it < 500; ++it) {
    Platoon p = DrawPlatoon(params, 9, it);
    ASSERT_EQ(p.n, 11);
    EXPECT_GE(p.v0_mps, 100.0 / 3.6);
    EXPECT_LE(p.v0_mps, 110.0 / 3.6);
    for (int i = 0; i < p.n; ++i) {
      EXPECT_GE(p.mass_kg[i], 900.0);
      EXPECT_LE(p.mass_kg[i], 2500.0);
      EXPECT_NEAR(p.length_m[i], 3.5 + 2.0 * (p.mass_kg[i] - 900.0) / 1600.0,
                  1e-12);
      EXPECT_GE(p.max_decel_mps2[i], 1.0);
      EXPECT_LE(p.max_decel_mps2[i], 9.81);
      if (i == 0) continue;
      EXPECT_GE(p.gap_m[i], 0.3 * p.v0_mps - 1e-9);
      EXPECT_LE(p.gap_m[i], 6.0 * p.v0_mps + 1e-9);
      EXPECT_GE(p.reaction_time_s[i], 0.1);
      EXPECT_LE(p.reaction_time_s[i], 3.0);
      EXPECT_NEAR(p.x0_m[i], p.x0_m[i - 1] - p.length_m[i - 1] - p.gap_m[i],
                  1e-9);
    }
    std::vector<int> order = p.icv_order;
    std::sort(order.begin(), order.end());
    for (int j = 0; j < 10; ++j) EXPECT_EQ(order[j], j + 2);
  }
}

TEST(DrawTest, NormalDrawsHaveTheirMoments) {
  Params params;
  params.hv.reaction_time_s = {1.1, 0.22, -100, 100};  // no clamping
  double sum = 0, sq = 0;
  const int n = 20000;
  for (int it = 0; it < n; ++it) {
    Platoon p = DrawPlatoon(params, 5, it);
    sum += p.reaction_time_s[1];
    sq += p.reaction_time_s[1] * p.reaction_time_s[1];
  }
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 1.1, 4 * 0.22 / std::sqrt(n));  // 4 standard errors
  EXPECT_NEAR(sd, 0.22, 0.22 * 0.03);
}

TEST(SimulationTest, EndsWhenEveryCarStopsOrAtTmax) {
  Params params;
  IterationRecord r = RunIteration(params, Algorithm::kDB, 1.0, 42, 3);
  EXPECT_LT(r.steps, 600);  // DB cars brake to a standstill
  params.time.t_max_s = 2.0;
  IterationRecord s = RunIteration(params, Algorithm::kDB, 1.0, 42, 3);
  EXPECT_EQ(s.steps, 20);
}

}  // namespace
}  // namespace simcore
