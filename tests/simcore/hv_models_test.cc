// The driver models beside the paper's (hv.model = idm, gipps, ovm) against
// their sources (docs/model.md section 4, "Other driver models"): IDM's
// equilibrium gap (Treiber et al. 2000), Gipps' safety property (Gipps 1981),
// Bando's stability criterion for the OVM on a ring (Bando et al. 1995); and
// the drivers' reaction-delay buffer in the simulator.
#include "hv_models.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "hv_following.h"
#include "rng.h"
#include "simcore/catalogue.h"
#include "simcore/param_registry.h"
#include "simcore/params.h"
#include "simcore/simulation.h"
#include "test_platoons.h"

namespace simcore {
namespace {

using hv_models::Perceived;
using testing::CarSpec;
using testing::MakePlatoon;

// --- IDM -----------------------------------------------------------------

// Treiber et al. 2000, eq. (4) with s1 = 0: s_e(v) = (s0 + v T) /
// sqrt(1 - (v / v0)^delta), here with Table 1's values written out.
double TreiberEquilibriumGap(double v) {
  const double v0 = 120.0 / 3.6, t = 1.6, s0 = 2.0;
  return (s0 + v * t) / std::sqrt(1.0 - std::pow(v / v0, 4.0));
}

TEST(IdmTest, DefaultsAreTreibersTable1) {
  const IdmParams p;
  EXPECT_EQ(p.desired_speed_kmh, 120.0);
  EXPECT_EQ(p.time_headway_s, 1.6);
  EXPECT_EQ(p.min_gap_m, 2.0);
  EXPECT_EQ(p.max_accel_mps2, 0.73);
  EXPECT_EQ(p.comfortable_decel_mps2, 1.67);
  EXPECT_EQ(p.delta, 4.0);
}

TEST(IdmTest, EquilibriumGapIsTreibers) {
  const IdmParams p;
  for (double v = 0.0; v <= 32.0; v += 2.0) {
    const double se = TreiberEquilibriumGap(v);
    EXPECT_NEAR(hv_models::IdmEquilibriumGap(p, v), se, 1e-9 * se) << v;
    // At s_e, dv = 0, the IDM neither accelerates nor brakes; closer it
    // brakes, farther it accelerates.
    EXPECT_NEAR(hv_models::IdmAccel(p, {se, v, v}), 0.0, 1e-12) << v;
    EXPECT_LT(hv_models::IdmAccel(p, {0.95 * se, v, v}), 0.0) << v;
    EXPECT_GT(hv_models::IdmAccel(p, {1.05 * se, v, v}), 0.0) << v;
  }
}

// A follower released anywhere behind a leader at constant speed settles at
// s_e(v_leader) (the IDM's steady state, integrated with the model function
// alone).
TEST(IdmTest, FollowerSettlesAtTheEquilibriumGap) {
  const IdmParams p;
  for (double v_lead : {10.0, 20.0, 28.0}) {
    for (double gap0 : {15.0, 150.0}) {
      double gap = gap0, v = v_lead;
      const double dt = 0.01;
      for (int k = 0; k < 60000; ++k) {
        const double a = hv_models::IdmAccel(p, {gap, v, v_lead});
        v = std::max(0.0, v + a * dt);
        gap += (v_lead - v) * dt;
      }
      EXPECT_NEAR(gap, TreiberEquilibriumGap(v_lead),
                  1e-3 * TreiberEquilibriumGap(v_lead))
          << v_lead << " " << gap0;
      EXPECT_NEAR(v, v_lead, 1e-4);
    }
  }
}

// --- Gipps ----------------------------------------------------------------

TEST(GippsTest, DriversFollowThePublishedDistributions) {
  const GippsParams g;
  Rng rng(7);
  const int n = 40000;
  double sa = 0, saa = 0, ss = 0, sss = 0, sv = 0;
  for (int i = 0; i < n; ++i) {
    const hv_models::GippsDriver d = DrawGippsDriver(g, rng);
    EXPECT_EQ(d.brake_mps2, -2.0 * d.accel_mps2);  // b_n = -2.0 a_n
    EXPECT_EQ(d.leader_brake_mps2, std::min(-3.0, (d.brake_mps2 - 3.0) / 2));
    EXPECT_EQ(d.tau_s, 2.0 / 3.0);
    sa += d.accel_mps2;
    saa += d.accel_mps2 * d.accel_mps2;
    ss += d.size_m;
    sss += d.size_m * d.size_m;
    sv += d.desired_mps;
  }
  const double ma = sa / n, ms = ss / n;
  EXPECT_NEAR(ma, 1.7, 0.01);  // N(1.7, 0.3^2)
  EXPECT_NEAR(std::sqrt(saa / n - ma * ma), 0.3, 0.01);
  EXPECT_NEAR(ms, 6.5, 0.01);  // N(6.5, 0.3^2)
  EXPECT_NEAR(std::sqrt(sss / n - ms * ms), 0.3, 0.01);
  EXPECT_NEAR(sv / n, 120.0 / 3.6, 0.05);
}

struct GippsRun {
  double min_spacing_m;  // min over time of x_leader - x_follower
  double size_m;         // the follower's s_{n-1}
};

// Gipps' own scheme: the follower's speed is updated every tau from eq. (6)
// on the state at t, positions by the mean speed (the speed is linear over
// tau); the leader cruises, then from a random time brakes at `leader_brake`
// to a stop. Returns the closest front-to-front spacing.
GippsRun RunGippsPair(const hv_models::GippsDriver& d, double v_lead,
                      double v_follow, double spacing, double brake_time_s,
                      double leader_brake) {
  const double tau = d.tau_s;
  double xl = spacing, vl = v_lead, xf = 0.0, vf = v_follow;
  double min_spacing = xl - xf;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * tau;
    // The follower decides on the state at t.
    const double vf_next = hv_models::GippsSpeed(d, xl - d.size_m - xf, vf, vl);
    // The leader over [t, t + tau]: exact for a constant deceleration to a
    // stop.
    const double b = t >= brake_time_s ? leader_brake : 0.0;
    double dxl;
    double vl_next = vl + b * tau;
    if (vl_next < 0.0) {
      dxl = vl * vl / (-2.0 * b);
      vl_next = 0.0;
    } else {
      dxl = 0.5 * (vl + vl_next) * tau;
    }
    xf += 0.5 * (vf + vf_next) * tau;
    vf = vf_next;
    xl += dxl;
    vl = vl_next;
    min_spacing = std::min(min_spacing, xl - xf);
    if (vl == 0.0 && vf == 0.0) break;
  }
  return {min_spacing, d.size_m};
}

// Gipps' safety property: behind a leader that brakes no harder than the
// driver's estimate b^, the driver keeps at least the leader's effective size
// s_{n-1} (it never collides), for drivers drawn from the published
// distributions, closing in from any distance at any speed.
TEST(GippsTest, NeverCollidesBehindALeaderBrakingAtMostAtTheEstimate) {
  const GippsParams g;
  Rng rng(1981);
  int harder_violations = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const hv_models::GippsDriver d = DrawGippsDriver(g, rng);
    const double v_lead = rng.Uniform(5.0, 35.0);
    const double v_follow = rng.Uniform(0.0, d.desired_mps);
    const double spacing = rng.Uniform(d.size_m + 50.0, 300.0);
    const double t_brake = rng.Uniform(0.0, 60.0);
    // Anywhere from gentle braking to exactly the estimate.
    const double b_lead = rng.Uniform(d.leader_brake_mps2, -0.5);
    const GippsRun run =
        RunGippsPair(d, v_lead, v_follow, spacing, t_brake, b_lead);
    ASSERT_GE(run.min_spacing_m, run.size_m - 1e-9)
        << "trial " << trial << " a " << d.accel_mps2 << " V " << d.desired_mps
        << " v_lead " << v_lead << " b_lead " << b_lead;
    // The same approach behind a leader that brakes twice as hard as the
    // estimate: the property does not extend to it.
    const GippsRun harder = RunGippsPair(d, v_lead, v_follow, spacing, t_brake,
                                         2.0 * d.leader_brake_mps2);
    harder_violations += harder.min_spacing_m < harder.size_m - 1e-9;
  }
  EXPECT_GT(harder_violations, 20);  // 59 of the 3000 with this seed
}

// --- OVM ------------------------------------------------------------------

TEST(OvmTest, OptimalVelocityIsBandosCalibratedFunction) {
  const OvmParams p;
  EXPECT_EQ(p.sensitivity_per_s, 2.0);
  for (double dx : {0.0, 10.0, 25.0, 40.0, 100.0}) {
    const double want = 16.8 * (std::tanh(0.086 * (dx - 25.0)) + 0.913);
    EXPECT_NEAR(hv_models::OvmOptimalVelocity(p, dx), want, 1e-12) << dx;
    const double h = 1e-5;
    EXPECT_NEAR(hv_models::OvmSlope(p, dx),
                (hv_models::OvmOptimalVelocity(p, dx + h) -
                 hv_models::OvmOptimalVelocity(p, dx - h)) /
                    (2 * h),
                1e-6);
  }
}

struct RingResult {
  double initial_spread_mps;  // max - min speed after the first second
  double final_spread_mps;    // over the last 100 s
  double final_min_mps;       // the slowest speed over the last 100 s
  double final_max_mps;
};

// n cars on a ring of n * headway metres, every car at V(headway) but the
// first displaced by 1 m; OVM with RT = 0, semi-implicit Euler at dt.
RingResult RunOvmRing(const OvmParams& p, int n, double headway, double dt,
                      double t_end) {
  const double length = n * headway;
  std::vector<double> x(n), v(n, hv_models::OvmOptimalVelocity(p, headway)),
      a(n);
  for (int i = 0; i < n; ++i) x[i] = (n - i) * headway;
  x[0] += 1.0;
  RingResult r{0, 0, 1e9, -1e9};
  const int steps = static_cast<int>(std::lround(t_end / dt));
  const int last = static_cast<int>(std::lround((t_end - 100.0) / dt));
  const int first = static_cast<int>(std::lround(1.0 / dt));
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < n; ++i) {
      const int pred = (i + n - 1) % n;
      double dx = x[pred] - x[i];
      if (dx < 0.0) dx += length;  // car 0's predecessor is car n - 1
      a[i] = hv_models::OvmAccel(p, dx, v[i]);
    }
    for (int i = 0; i < n; ++i) {
      v[i] += a[i] * dt;
      x[i] += v[i] * dt;
    }
    if (k == first) {
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      r.initial_spread_mps = *hi - *lo;
    }
    if (k >= last) {
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      r.final_min_mps = std::min(r.final_min_mps, *lo);
      r.final_max_mps = std::max(r.final_max_mps, *hi);
    }
  }
  r.final_spread_mps = r.final_max_mps - r.final_min_mps;
  return r;
}

// Bando et al. 1995: uniform flow at headway h is stable for a > 2 V'(h) and
// unstable below, where a perturbation grows into stop-and-go waves. With the
// calibrated V, RT = 0, dt = 0.01 s, 50 cars at h = 32 m (V(h) = 24.4 m/s;
// just below the threshold the waves' amplitude is bounded by the
// coexistence curve, which at the steepest V, h = 25 m, is 8-22 m/s: slow
// and go; at 32 m the slow phase nearly stops).
TEST(OvmTest, BandosCriterionOnA50CarRing) {
  const double h = 32.0;
  OvmParams p;
  const double critical = 2.0 * hv_models::OvmSlope(p, h);
  const double v_eq = hv_models::OvmOptimalVelocity(p, h);

  p.sensitivity_per_s = 1.1 * critical;
  const RingResult stable = RunOvmRing(p, 50, h, 0.01, 1500.0);
  EXPECT_LT(stable.final_spread_mps, 0.1 * stable.initial_spread_mps)
      << "a = 1.1 * 2V'(h): " << stable.final_spread_mps;
  EXPECT_GT(stable.final_min_mps, 0.99 * v_eq);

  p.sensitivity_per_s = 0.9 * critical;
  const RingResult waves = RunOvmRing(p, 50, h, 0.01, 1500.0);
  // Stop-and-go: the 1 m displacement has grown into a wave in which cars
  // slow to a tenth of V(h) and speed up beyond it.
  EXPECT_LT(waves.final_min_mps, 0.1 * v_eq)
      << "a = 0.9 * 2V'(h): slowest " << waves.final_min_mps;
  EXPECT_GT(waves.final_max_mps, 1.15 * v_eq)
      << "a = 0.9 * 2V'(h): fastest " << waves.final_max_mps;
}

// --- the drivers in the simulator ------------------------------------------

Params WithModel(const char* model) {
  Params params;
  EXPECT_TRUE(SetParamFromText(params, "hv.model", model).ok());
  return params;
}

// What each driver decides at step k is its model's function of what it
// perceived at step k - d_i (the initial state before step 0): a real delay,
// per driver.
TEST(FollowingDriverTest, DecidesOnWhatItSawRtAgo) {
  for (const char* model : {"idm", "gipps", "ovm"}) {
    const Params params = WithModel(model);
    const Platoon p = MakePlatoon(
        25.0,
        {CarSpec{1500, 4, 6.0}, CarSpec{1200, 4.5, 7.0, 40.0, 0.7},
         CarSpec{1800, 5, 6.5, 45.0, 1.25}, CarSpec{1600, 4, 6, 50, 0.1}});
    Simulator sim(params);
    IterationRecord rec;
    std::vector<TraceSample> trace;
    sim.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
    const int n = p.n;
    std::unique_ptr<Driver> driver = MakeDriver(params);
    auto* following = dynamic_cast<FollowingDriver*>(driver.get());
    ASSERT_NE(following, nullptr) << model;
    driver->BeginIteration(p);
    EXPECT_EQ(following->delay_steps()[1], 7);
    EXPECT_EQ(following->delay_steps()[2], 13);
    EXPECT_EQ(following->delay_steps()[3], 1);
    std::vector<Perceived> seen;  // per step and car
    const std::vector<double> zeros(n, 0.0);
    int differs = 0;
    for (size_t k = 0; (k + 2) * n <= trace.size(); ++k) {
      std::vector<double> x(n), v(n), a(n);
      for (int i = 0; i < n; ++i) {
        x[i] = trace[k * n + i].x_m;
        v[i] = trace[k * n + i].v_mps;
        a[i] = trace[k * n + i].a_mps2;
        seen.push_back({i == 0 ? 0.0 : x[i - 1] - x[i] - p.length_m[i - 1],
                        v[i], i == 0 ? 0.0 : v[i - 1]});
      }
      driver->Sense(static_cast<int>(k), x.data(), v.data(), a.data(),
                    zeros.data());
      const std::vector<int> hvs = {1, 2, 3};
      std::vector<double> a_des(n, 0.0);
      driver->Decide(static_cast<int>(k), hvs, a_des.data());
      for (int i : hvs) {
        const int back =
            std::max(0, static_cast<int>(k) - following->delay_steps()[i]);
        const Perceived& then = seen[back * n + i];
        double want = 0.0;
        if (params.hv.model == HvModel::kIdm) {
          want = hv_models::IdmAccel(params.hv.idm, then);
        } else if (params.hv.model == HvModel::kGipps) {
          want = hv_models::GippsAccel(following->gipps_drivers()[i], then,
                                       p.length_m[i - 1]);
        } else {
          want = hv_models::OvmAccel(
              params.hv.ovm, then.gap_m + p.length_m[i - 1], then.v_mps);
        }
        EXPECT_EQ(a_des[i], want) << model << " k " << k << " car " << i + 1;
        const double clamped = std::clamp(want, -p.max_decel_mps2[i],
                                          params.kinematics.a_max_mps2);
        EXPECT_EQ(trace[(k + 1) * n + i].a_des_mps2, clamped);
        // Not the same as deciding on the present.
        const Perceived& now = seen[k * n + i];
        differs += now.gap_m != then.gap_m;
      }
    }
    EXPECT_GT(differs, 20) << model;
  }
}

// Gipps' drivers come from their own stream: the same for every algorithm
// and MPR of an iteration, and the platoon's draws are the paper's.
TEST(FollowingDriverTest, GippsDriversComeFromTheirOwnStream) {
  const Params gipps = WithModel("gipps");
  const Params paper;
  const Platoon a = DrawPlatoon(gipps, 42, 3);
  const Platoon b = DrawPlatoon(paper, 42, 3);
  EXPECT_EQ(a.reaction_time_s, b.reaction_time_s);
  EXPECT_EQ(a.icv_order, b.icv_order);
  FollowingDriver d1(gipps), d2(gipps);
  d1.BeginIteration(a);
  d2.BeginIteration(a);
  ASSERT_EQ(d1.gipps_drivers().size(), static_cast<size_t>(a.n));
  Rng rng(IterationStreams::OwnSeed(
      static_cast<uint64_t>(a.stream_seed),
      static_cast<uint8_t>(StreamPurpose::kDriverModel)));
  for (int i = 1; i < a.n; ++i) {
    const hv_models::GippsDriver want = DrawGippsDriver(gipps.hv.gipps, rng);
    EXPECT_EQ(d1.gipps_drivers()[i].accel_mps2, want.accel_mps2);
    EXPECT_EQ(d2.gipps_drivers()[i].size_m, want.size_m);
    EXPECT_EQ(d1.gipps_drivers()[i].desired_mps, want.desired_mps);
  }
  const Platoon c = DrawPlatoon(gipps, 42, 4);
  d2.BeginIteration(c);
  EXPECT_NE(d2.gipps_drivers()[1].accel_mps2, d1.gipps_drivers()[1].accel_mps2);
}

// Every model runs a study's iterations to a finite record; a paper study's
// records do not depend on the new keys (they are not read).
TEST(FollowingDriverTest, EveryModelRunsIterations) {
  for (const char* model : {"idm", "gipps", "ovm"}) {
    const Params params = WithModel(model);
    ASSERT_TRUE(ValidateParams(params).ok());
    for (uint64_t it = 0; it < 20; ++it) {
      const IterationRecord r =
          RunIteration(params, Algorithm::kSD, 0.0, 5, it);
      EXPECT_GT(r.steps, 10) << model;
      EXPECT_TRUE(std::isfinite(r.min_gap_m)) << model;
    }
  }
  Params changed;
  ASSERT_TRUE(SetParamFromText(changed, "hv.idm.time_headway_s", "1.0").ok());
  ASSERT_TRUE(SetParamFromText(changed, "hv.gipps.tau_s", "1.0").ok());
  for (uint64_t it = 0; it < 10; ++it) {
    const IterationRecord x =
        RunIteration(Params{}, Algorithm::kSD, 0.5, 9, it);
    const IterationRecord y = RunIteration(changed, Algorithm::kSD, 0.5, 9, it);
    EXPECT_EQ(x.min_gap_m, y.min_gap_m);
    EXPECT_EQ(x.crashes, y.crashes);
    EXPECT_EQ(x.steps, y.steps);
  }
}

// The rows: TKED predicts only the paper's rule; the drivers' memory (the
// cost model's) is their delay histories.
TEST(FollowingDriverTest, CatalogueRowsOfTheModels) {
  const Params params;
  for (const DriverModelInfo& row : DriverModelCatalogue()) {
    EXPECT_EQ(row.tked_predicts_model, row.model == HvModel::kPaper)
        << row.name;
    // The paper's driver is the cost model's unit; the others cost more.
    EXPECT_EQ(row.extra_cost_weight > 0.0, row.model != HvModel::kPaper)
        << row.name;
  }
  const int64_t n = params.platoon.n_vehicles;
  const int64_t d = 30;  // ceil(3.0 s / 0.1 s): hv.reaction_time_s.max
  EXPECT_EQ(DriverModelInfoOf(HvModel::kPaper).driver_bytes(params), 0);
  Params delayed;
  delayed.hv.reaction = HvReaction::kDelayed;
  EXPECT_EQ(DriverModelInfoOf(HvModel::kPaper).driver_bytes(delayed),
            8 * n * (d + 1));
  EXPECT_GE(DriverModelInfoOf(HvModel::kIdm).driver_bytes(params),
            24 * n * (d + 1));
}

// Bad values get the registry's named errors.
TEST(FollowingDriverTest, BadValuesAreNamed) {
  Params p;
  Status s = SetParamFromText(p, "hv.model", "krauss");
  EXPECT_EQ(s.field(), "hv.model");
  s = SetParamFromText(p, "hv.idm.delta", "0");
  EXPECT_EQ(s.field(), "hv.idm.delta");
  EXPECT_NE(s.message().find("outside the valid range"), std::string::npos);
  s = SetParamFromText(p, "hv.ovm.sensitivity_per_s", "-1");
  EXPECT_EQ(s.field(), "hv.ovm.sensitivity_per_s");
  ASSERT_TRUE(SetParamFromText(p, "hv.gipps.max_accel_mps2.min", "3").ok());
  s = ValidateParams(p);
  EXPECT_EQ(s.field(), "hv.gipps.max_accel_mps2.max");
  // Every new key is left out of a configuration at its default.
  for (const ParamInfo& info : ParamRegistry()) {
    if (info.key.starts_with("hv.idm.") || info.key.starts_with("hv.gipps.") ||
        info.key.starts_with("hv.ovm.")) {
      EXPECT_TRUE(info.omitted_at_default) << info.key;
    }
  }
}

}  // namespace
}  // namespace simcore
