// The surrogate safety measures (simcore/ssm.h, docs/model.md section 7b)
// against hand-computed cases, the delta-v against momentum conservation with
// restitution, the simulator's record against a recomputation from its own
// trace, and the point statistics of summary/2.
#include "simcore/ssm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "simcore/models.h"
#include "simcore/simulation.h"
#include "simcore/stats.h"
#include "test_platoons.h"

namespace simcore {
namespace {

using testing::CarSpec;
using testing::MakePlatoon;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A follower at 30 m/s closing at a constant 10 m/s on a predecessor at
// 20 m/s, 50 m ahead, sampled every 0.5 s: TTC_k = 5 - 0.5 k, 4.5 down to 0
// at k = 10. With TTC* = 3 s the samples k = 4..10 (TTC 3, 2.5, ..., 0) are
// exposed: TET = 7 * 0.5 = 3.5 s, TIT = 0.5 (0 + 0.5 + ... + 3) = 5.25 s^2;
// DRAC_k = 100 / (2 (50 - 5 k)), largest at k = 9 (gap 5 m): 10 m/s^2 (at
// k = 10 the gap is 0: contact, no DRAC); MTTC = TTC (no accelerations), its
// minimum 0 at contact.
TEST(SsmTest, ConstantClosingSpeedGivesTheClosedFormTetTitDrac) {
  SsmParams ssm;  // TTC* = 3 s
  SsmAccumulator acc;
  for (int k = 1; k <= 10; ++k) {
    SsmLane lane;
    lane.gap_m = 50.0 - 5.0 * k;
    lane.v_mps = 30.0;
    lane.pred_v_mps = 20.0;
    SsmAddLane(ssm, 0.5, lane, &acc);
  }
  EXPECT_DOUBLE_EQ(acc.tet_s, 3.5);
  EXPECT_DOUBLE_EQ(acc.tit_s2, 5.25);
  EXPECT_DOUBLE_EQ(acc.drac_max_mps2, 10.0);
  EXPECT_DOUBLE_EQ(acc.mttc_min_s, 0.0);
  // The continuous limit (dt -> 0): TET = TTC* = 3 s, TIT = TTC*^2 / 2.
  SsmAccumulator fine;
  const int steps = 50000;
  const double dt = 5.0 / steps;
  for (int k = 1; k < steps; ++k) {
    SsmAddLane(ssm, dt, {50.0 - 10.0 * k * dt, 30.0, 20.0, 0.0, 0.0}, &fine);
  }
  EXPECT_NEAR(fine.tet_s, 3.0, 2 * dt);
  EXPECT_NEAR(fine.tit_s2, 4.5, 4 * dt);
}

// A follower at 20 m/s braking at 2 m/s^2 towards a stopped car 36 m ahead:
// TTC = 36 / 20 = 1.8 s; DRAC = 20^2 / (2 * 36) = 50/9 m/s^2; MTTC solves
// 36 = 20 t - t^2: t = 10 - sqrt(100 - 36) = 2 s.
TEST(SsmTest, ConstantDecelerationApproachGivesTheClosedFormMttc) {
  EXPECT_DOUBLE_EQ(TimeToCollision(36.0, 20.0), 1.8);
  EXPECT_DOUBLE_EQ(DecelerationToAvoidCrash(36.0, 20.0), 50.0 / 9.0);
  EXPECT_DOUBLE_EQ(ModifiedTimeToCollision(36.0, 20.0, -2.0), 2.0);
  // Braking harder than v^2 / (2 s) = 50/9: the pair stops apart, no MTTC.
  EXPECT_EQ(ModifiedTimeToCollision(36.0, 20.0, -6.0), kInf);
  // No relative acceleration: MTTC = TTC.
  EXPECT_DOUBLE_EQ(ModifiedTimeToCollision(36.0, 20.0, 0.0), 1.8);
  // Not closing now, but the predecessor brakes at 4 m/s^2 harder than the
  // follower: dv = -2, da = 4, s = 10: 10 = -2 t + 2 t^2, t = (1 + sqrt 21)/2.
  // TTC sees nothing; MTTC does.
  EXPECT_EQ(TimeToCollision(10.0, -2.0), kInf);
  EXPECT_DOUBLE_EQ(DecelerationToAvoidCrash(10.0, -2.0), 0.0);
  EXPECT_NEAR(ModifiedTimeToCollision(10.0, -2.0, 4.0),
              (1.0 + std::sqrt(21.0)) / 2.0, 1e-12);
  // Opening and the follower falling back: never.
  EXPECT_EQ(ModifiedTimeToCollision(10.0, -2.0, -1.0), kInf);
  EXPECT_EQ(ModifiedTimeToCollision(10.0, -2.0, 0.0), kInf);
  // The accumulator: TET counts 1.8 <= 3 for dt, TIT (3 - 1.8) dt.
  SsmParams ssm;
  SsmAccumulator acc;
  SsmAddLane(ssm, 0.1, {36.0, 20.0, 0.0, -2.0, 0.0}, &acc);
  EXPECT_DOUBLE_EQ(acc.tet_s, 0.1);
  EXPECT_DOUBLE_EQ(acc.tit_s2, (3.0 - 1.8) * 0.1);
  EXPECT_DOUBLE_EQ(acc.drac_max_mps2, 50.0 / 9.0);
  EXPECT_DOUBLE_EQ(acc.mttc_min_s, 2.0);
  // A lower threshold: 1.8 s is not exposed below TTC* = 1.5 s.
  ssm.ttc_threshold_s = 1.5;
  SsmAccumulator low;
  SsmAddLane(ssm, 0.1, {36.0, 20.0, 0.0, -2.0, 0.0}, &low);
  EXPECT_EQ(low.tet_s, 0.0);
  EXPECT_EQ(low.tit_s2, 0.0);
}

// The accumulator's shortcuts (no division or square root where the value
// cannot count) give exactly what the plain definitions give, lane by lane.
TEST(SsmTest, TheAccumulatorEqualsThePlainDefinitions) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> gap(-1.0, 60.0), v(0.0, 35.0),
      a(-9.0, 2.0);
  SsmParams ssm;
  for (int run = 0; run < 200; ++run) {
    SsmAccumulator fast, plain;
    for (int k = 0; k < 500; ++k) {
      SsmLane lane{gap(rng), v(rng), v(rng), a(rng), a(rng)};
      if (k % 7 == 0) lane.pred_v_mps = lane.v_mps;  // not closing
      if (k % 11 == 0) lane.a_mps2 = lane.pred_a_mps2;
      SsmAddLane(ssm, 0.1, lane, &fast);
      const double dv = lane.v_mps - lane.pred_v_mps;
      const double ttc = TimeToCollision(lane.gap_m, dv);
      if (ttc <= ssm.ttc_threshold_s) {
        plain.tet_s += 0.1;
        plain.tit_s2 += (ssm.ttc_threshold_s - ttc) * 0.1;
      }
      plain.drac_max_mps2 = std::max(plain.drac_max_mps2,
                                     DecelerationToAvoidCrash(lane.gap_m, dv));
      plain.mttc_min_s =
          std::min(plain.mttc_min_s,
                   ModifiedTimeToCollision(lane.gap_m, dv,
                                           lane.a_mps2 - lane.pred_a_mps2));
    }
    EXPECT_EQ(fast.tet_s, plain.tet_s);
    EXPECT_EQ(fast.tit_s2, plain.tit_s2);
    EXPECT_EQ(fast.drac_max_mps2, plain.drac_max_mps2);
    EXPECT_EQ(fast.mttc_min_s, plain.mttc_min_s);
  }
}

// Eqs. (14)-(15) conserve momentum and scale the closing speed by -e; each
// car's change of speed is then the impulse over its mass, which is what
// ImpactDeltaV gives.
TEST(SsmTest, DeltaVIsTheImpulseOfMomentumConservationWithRestitution) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mass(900.0, 2500.0), v(0.0, 40.0),
      e(0.0, 1.0);
  for (int t = 0; t < 1000; ++t) {
    const double m_front = mass(rng), m_rear = mass(rng), cr = e(rng);
    const double v_front = v(rng), v_rear = v_front + 0.1 + v(rng) / 4;
    const CollisionOutcome c = Collide(m_front, v_front, m_rear, v_rear, cr);
    // The collision law itself: momentum, restitution.
    EXPECT_NEAR(m_front * c.v_pred_mps + m_rear * c.v_follower_mps,
                m_front * v_front + m_rear * v_rear, 1e-9 * m_rear * v_rear);
    EXPECT_NEAR(c.v_pred_mps - c.v_follower_mps, cr * (v_rear - v_front),
                1e-9 * v_rear);
    const CrashDeltaV dv = ImpactDeltaV(m_front, m_rear, v_rear - v_front, cr);
    EXPECT_NEAR(dv.front_mps, c.v_pred_mps - v_front, 1e-9 * v_rear);
    EXPECT_NEAR(dv.rear_mps, v_rear - c.v_follower_mps, 1e-9 * v_rear);
    EXPECT_NEAR(m_front * dv.front_mps, m_rear * dv.rear_mps,
                1e-9 * m_rear * v_rear);
  }
  // By hand: 1000 kg struck by 2000 kg at 9 m/s, e = 0.5:
  // dv_front = 1.5 * 2000 / 3000 * 9 = 9, dv_rear = 1.5 * 1000 / 3000 * 9.
  const CrashDeltaV dv = ImpactDeltaV(1000.0, 2000.0, 9.0, 0.5);
  EXPECT_DOUBLE_EQ(dv.front_mps, 9.0);
  EXPECT_DOUBLE_EQ(dv.rear_mps, 4.5);
}

TEST(SsmTest, InjuryRiskIsTheLogLogisticCurveOfItsParameters) {
  SsmParams ssm;  // dv50 = 31.7398 m/s, k = 4
  EXPECT_EQ(InjuryRisk(ssm, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(InjuryRisk(ssm, ssm.injury_dv50_mps), 0.5);
  EXPECT_DOUBLE_EQ(InjuryRisk(ssm, ssm.injury_dv50_mps / 2.0), 1.0 / 17.0);
  // Joksch's (dv / dv50)^4 at small dv.
  const double small = ssm.injury_dv50_mps / 10.0;
  EXPECT_NEAR(InjuryRisk(ssm, small), 1e-4, 1e-7);
  ssm.injury_dv50_mps = 10.0;
  ssm.injury_shape = 2;
  EXPECT_DOUBLE_EQ(InjuryRisk(ssm, 20.0), 1.0 / (1.0 + 0.25));
  double last = 0.0;
  for (double d = 0.5; d < 60.0; d += 0.5) {
    const double r = InjuryRisk(ssm, d);
    EXPECT_GT(r, last);
    EXPECT_LT(r, 1.0);
    last = r;
  }
}

// The simulator's record: its measures equal a recomputation from its own
// trace (after every step, every pair), and every crash's delta-v follows
// from the masses, the impact speed and the restitution.
TEST(SsmTest, TheRecordMatchesTheMeasuresOfItsTrace) {
  Params params;
  params.crash.restitution = 0.3;
  const std::vector<CarSpec> cars = {
      CarSpec{1200, 4, 8.0}, CarSpec{1800, 4.5, 6.0, 6.0, 1.6, 0.6},
      CarSpec{1000, 4, 5.0, 9.0, 1.2}, CarSpec{2200, 5, 5.5, 4.0, 2.0, 0.5},
      CarSpec{1500, 4, 6.0, 12.0, 0.9}};
  const Platoon p = MakePlatoon(28.0, cars);
  for (Algorithm alg : {Algorithm::kSD, Algorithm::kDB}) {
    for (int icvs : {0, 2}) {
      Simulator sim(params);
      IterationRecord rec;
      std::vector<TraceSample> trace;
      sim.RunPlatoon(alg, p, icvs, 0, &rec, &trace);
      const int n = p.n;
      const double dt = params.time.dt_s, ttc_star = 3.0;
      double tet = 0, tit = 0, drac = 0, mttc = kInf;
      for (int k = 0; k < rec.steps; ++k) {
        for (int car = 2; car <= n; ++car) {
          const TraceSample& f = trace[(k + 1) * n + car - 1];
          const TraceSample& l = trace[(k + 1) * n + car - 2];
          const double dv = f.v_mps - l.v_mps, s = std::max(f.gap_m, 0.0);
          if (dv > 0 && s / dv <= ttc_star) {
            tet += dt;
            tit += (ttc_star - s / dv) * dt;
          }
          if (dv > 0 && f.gap_m > 0)
            drac = std::max(drac, dv * dv / (2 * f.gap_m));
          mttc = std::min(
              mttc, ModifiedTimeToCollision(f.gap_m, dv, f.a_mps2 - l.a_mps2));
        }
      }
      EXPECT_NEAR(rec.tet_s, tet, 1e-9) << AlgorithmName(alg) << icvs;
      EXPECT_NEAR(rec.tit_s2, tit, 1e-9);
      EXPECT_DOUBLE_EQ(rec.drac_max_mps2, drac);
      EXPECT_DOUBLE_EQ(rec.mttc_min_s, mttc);
      // An approach this tight has exposure and a finite MTTC.
      EXPECT_GT(rec.tet_s, 0.0);
      EXPECT_GT(rec.tit_s2, 0.0);
      EXPECT_LT(rec.mttc_min_s, kInf);
      if (icvs == 0) {
        ASSERT_GT(rec.crashes, 0);
      }
      for (const CrashRecord& c : rec.crash_records) {
        const double mf = cars[c.car - 2].mass_kg, mr = cars[c.car - 1].mass_kg;
        const double j = 1.3 * c.impact_speed_mps / (mf + mr);
        EXPECT_NEAR(c.delta_v_front_mps, j * mr, 1e-12);
        EXPECT_NEAR(c.delta_v_rear_mps, j * mf, 1e-12);
        EXPECT_DOUBLE_EQ(c.injury_risk,
                         InjuryRisk(params.ssm, std::max(j * mr, j * mf)));
      }
    }
  }
}

// Records stored before the measures (NaN) are counted apart and left out;
// the recorded ones give means, CIs and quantiles.
TEST(SsmTest, PointStatisticsLeaveOutUnrecordedRecords) {
  Params params;
  params.platoon.n_vehicles = 3;
  PointAggregator agg(params, Algorithm::kSD, 0.5);
  IterationRecord r;
  r.layout = "HH";
  const double tets[] = {1.0, 2.0, 6.0};
  for (double t : tets) {
    r.tet_s = t;
    r.tit_s2 = 2 * t;
    r.drac_max_mps2 = t;  // > 3 m/s^2 once
    r.mttc_min_s = t == 6.0 ? kNoTtc : t;
    r.crashes = 1;
    r.crash_records = {CrashRecord{3, 1.0, 5.0, 1000.0, VehicleType::kHV,
                                   VehicleType::kHV, t, t / 2, 0.1 * t}};
    agg.Add(r);
  }
  IterationRecord old;  // as read from a row stored before migration 0007
  old.crashes = 1;
  old.crash_records = {
      CrashRecord{2, 1.0, 5.0, 1000.0, VehicleType::kHV, VehicleType::kHV}};
  EXPECT_TRUE(std::isnan(old.tet_s));
  agg.Add(old);
  const SsmPointStats s = agg.Finish().ssm;
  EXPECT_EQ(s.recorded_iterations, 3u);
  EXPECT_EQ(s.unrecorded_iterations, 1u);
  EXPECT_EQ(s.tet_s.n, 3u);
  EXPECT_DOUBLE_EQ(*s.tet_s.mean, 3.0);
  // sd = sqrt(((1-3)^2 + (2-3)^2 + (6-3)^2) / 2) = sqrt(7).
  const double half = 1.959963984540054 * std::sqrt(7.0 / 3.0);
  EXPECT_NEAR(s.tet_s.ci95->lo, 3.0 - half, 1e-12);
  EXPECT_NEAR(s.tet_s.ci95->hi, 3.0 + half, 1e-12);
  EXPECT_NEAR(*s.tet_s.median, 2.0, 2.0 * 1e-3);
  EXPECT_DOUBLE_EQ(*s.tit_s2.mean, 6.0);
  EXPECT_EQ(s.mttc_min_s.n, 2u);
  EXPECT_EQ(s.mttc_none, 1u);
  EXPECT_DOUBLE_EQ(*s.mttc_min_s.mean, 1.5);
  EXPECT_EQ(s.drac_conflicts, 1u);
  EXPECT_DOUBLE_EQ(s.drac_conflict_probability, 1.0 / 3.0);
  EXPECT_EQ(s.recorded_crashes, 3u);
  EXPECT_EQ(s.unrecorded_crashes, 1u);
  EXPECT_DOUBLE_EQ(*s.delta_v_front_mps.mean, 3.0);
  EXPECT_DOUBLE_EQ(*s.delta_v_rear_mps.mean, 1.5);
  ASSERT_EQ(s.by_car.size(), 2u);
  EXPECT_EQ(s.by_car[0].car, 2);
  EXPECT_EQ(s.by_car[0].delta_v_front_mps.n, 0u);  // only the old crash
  EXPECT_FALSE(s.by_car[0].delta_v_front_mps.mean);
  EXPECT_EQ(s.by_car[1].delta_v_front_mps.n, 3u);
  EXPECT_DOUBLE_EQ(*s.by_car[1].injury_risk.mean, 0.3);
}

}  // namespace
}  // namespace simcore
