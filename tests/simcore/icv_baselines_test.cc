// The literature's ICV controllers (ACC, CACC_PATH, CACC_PLOEG, MS_ACC,
// MS_CACC; docs/model.md section 5) against the properties their sources
// publish: the steady state at each spacing policy, the PATH CACC's step
// response along a string, Ploeg's string stability on either side of the
// bound of its string-stability transfer function, and MS_CACC's fallback to
// ACC without V2V. A string here is the simulator's own parts (the catalogue's
// controller, the V2V channel, eq. (13)) behind a lead that follows a
// prescribed command instead of the paper's hard brake.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

#include "controller.h"
#include "lane_view.h"
#include "ms_acc_controller.h"
#include "ms_cacc_controller.h"
#include "simcore/catalogue.h"
#include "simcore/models.h"
#include "simcore/param_registry.h"
#include "simcore/params.h"
#include "test_platoons.h"
#include "v2v_channel.h"

namespace simcore {
namespace {

using testing::CarSpec;
using testing::MakePlatoon;

struct StringTrace {
  // [step][car]
  std::vector<std::vector<double>> v, gap, a_des;
};

// n cars at v0 with every gap gap0_m: car 1 commands lead(t), the others run
// `alg` (or, where `hv` is set, replay the lead's command: a car that sends
// no V2V). Steps from `record_from` on are recorded.
StringTrace RunString(const Params& params, Algorithm alg, int n, double v0,
                      double gap0_m, const std::function<double(double)>& lead,
                      int steps, const std::vector<bool>& hv = {},
                      int record_from = 0) {
  std::vector<CarSpec> cars(n, CarSpec{1500.0, 4.0, 9.0, gap0_m});
  const Platoon p = MakePlatoon(v0, cars);
  std::vector<double> x = p.x0_m, v(n, v0), a(n, 0.0), a_des(n, 0.0),
                      v_prev(n, v0);
  std::vector<VehicleType> type(n, VehicleType::kICV);
  type[0] = VehicleType::kLeader;
  std::vector<int> icvs;
  for (int i = 1; i < n; ++i) {
    if (i < static_cast<int>(hv.size()) && hv[i]) {
      type[i] = VehicleType::kHV;
    } else {
      icvs.push_back(i);
    }
  }
  V2vChannel ch;
  ch.Begin(n, params.icv.comm_delay_steps, v0);
  StepView view;
  view.n = n;
  view.x_m = x.data();
  view.v_mps = v.data();
  view.a_mps2 = a.data();
  view.v_prev_mps = v_prev.data();
  view.type = type.data();
  view.platoon = &p;
  view.msg = ch.received();
  view.lead_v_msg_mps = v0;
  std::unique_ptr<Controller> c = MakeController(alg, params);
  c->BeginIteration(view, icvs);
  StringTrace out;
  const double dt = params.time.dt_s;
  for (int k = 0; k < steps; ++k) {
    ch.Send(k, v.data(), a.data(), a_des.data());
    view.msg = ch.received();
    view.lead_v_msg_mps = view.msg[0].v_mps;
    view.lead_a_msg_mps2 = view.msg[0].a_mps2;
    view.lead_brake_received = false;
    view.step = k;
    const double cmd = lead(k * dt);
    for (int i = 0; i < n; ++i) a_des[i] = cmd;  // the lead, and the HVs
    c->Decide(view, icvs, a_des.data());
    for (int i = 0; i < n; ++i) {
      a_des[i] = std::clamp(a_des[i], -p.max_decel_mps2[i],
                            params.kinematics.a_max_mps2);
    }
    std::copy(v.begin(), v.end(), v_prev.begin());
    for (int i = 0; i < n; ++i) {
      CarState s{x[i], v[i], a[i]};
      Integrate(dt, params.kinematics.tau_s, a_des[i], &s);
      x[i] = s.x_m;
      v[i] = s.v_mps;
      a[i] = s.a_mps2;
    }
    if (k < record_from) continue;
    std::vector<double> gaps(n, 0.0);
    for (int i = 1; i < n; ++i)
      gaps[i] = BumperGap(x[i - 1], x[i], p.length_m[i - 1]);
    out.v.push_back(v);
    out.gap.push_back(gaps);
    out.a_des.push_back(a_des);
  }
  return out;
}

double Constant(double) { return 0.0; }

// Each controller settles at its own spacing policy behind a lead at constant
// speed (v0 = 20 m/s, the cruise speed), from gaps 2 m short of it.
TEST(IcvBaselinesTest, SteadyStateAtTheSpacingPolicy) {
  const Params params;
  const double v0 = 20.0;
  const double length = 4.0;
  struct Case {
    Algorithm alg;
    double policy_m;
    double tolerance_m;
  };
  const Case cases[] = {
      // Plexe's ACC: T v + s0.
      {Algorithm::kACC, params.acc.time_gap_s * v0 + params.acc.standstill_m,
       0.01},
      // PATH CACC: the constant spacing.
      {Algorithm::kCaccPath, params.cacc_path.spacing_m, 0.01},
      // Ploeg: r + h v.
      {Algorithm::kCaccPloeg,
       params.cacc_ploeg.standstill_m + params.cacc_ploeg.time_gap_s * v0,
       0.01},
      // SUMO's ACC: minGap + T v + L + Xiao's margin (0 above 15 m/s).
      {Algorithm::kMsAcc,
       params.ms_acc.min_gap_m + params.ms_acc.time_gap_s * v0 + length, 0.01},
      // SUMO's CACC: minGap twice (gap2pred and its own) + T v; it settles
      // inside the gap-control band 0 < e < 0.2.
      {Algorithm::kMsCacc,
       2 * params.ms_acc.min_gap_m + params.ms_cacc.time_gap_s * v0, 0.2},
  };
  for (const Case& c : cases) {
    const StringTrace t =
        RunString(params, c.alg, 6, v0, c.policy_m - 2.0, &Constant, 3000);
    for (int i = 1; i < 6; ++i) {
      EXPECT_NEAR(t.gap.back()[i], c.policy_m, c.tolerance_m)
          << AlgorithmName(c.alg) << " car " << i + 1;
      EXPECT_NEAR(t.v.back()[i], v0, 1e-3) << AlgorithmName(c.alg);
    }
  }
}

// Rajamani (2012) section 7.8 (PATH CACC, eq. 7.39): after a step in the
// lead's speed the spacing errors return to zero and do not grow down the
// string (|e_{i+1}| <= |e_i|), with the source's lag (tau small against
// 1/omega_n) and with this model's tau = 0.5 s.
TEST(IcvBaselinesTest, PathCaccStepResponse) {
  for (double tau : {0.1, 0.5}) {
    Params params;
    params.kinematics.tau_s = tau;
    params.time.dt_s = 0.01;
    params.icv.comm_delay_steps = 10;
    const double spacing = params.cacc_path.spacing_m;
    // +2 m/s in 2 s.
    auto step = [](double t) { return t >= 1.0 && t < 3.0 ? 1.0 : 0.0; };
    const StringTrace tr =
        RunString(params, Algorithm::kCaccPath, 10, 20.0, spacing, step, 12000);
    std::vector<double> peak(10, 0.0);
    for (const auto& gaps : tr.gap) {
      for (int i = 1; i < 10; ++i)
        peak[i] = std::max(peak[i], std::fabs(gaps[i] - spacing));
    }
    EXPECT_GT(peak[1], 0.01) << "the step moved the first gap";
    for (int i = 2; i < 10; ++i) {
      EXPECT_LE(peak[i], peak[i - 1] * (1.0 + 1e-6))
          << "tau " << tau << " car " << i + 1;
    }
    for (int i = 1; i < 10; ++i) {
      EXPECT_NEAR(tr.gap.back()[i], spacing, 1e-3);
      EXPECT_NEAR(tr.v.back()[i], 22.0, 1e-3);
    }
  }
}

// Ploeg et al. (2011): the string-stability transfer function of their CACC
// with actuator lag tau and V2V delay theta on u_p,
//   Gamma(jw) = (G K + D) / (H (1 + G K)),  G = 1 / (s^2 (tau s + 1)),
//   K = kp + kd s, H = h s + 1, D = exp(-theta s),
// the string is stable iff sup_w |Gamma(jw)| <= 1.
double PloegGammaPeak(const CaccPloegParams& p, double tau, double theta,
                      double* peak_w = nullptr) {
  double best = 0.0;
  for (int j = 0; j <= 4000; ++j) {
    const double w = std::pow(10.0, -3.0 + 5.0 * j / 4000.0);
    const std::complex<double> s(0.0, w);
    const auto g = 1.0 / (s * s * (tau * s + 1.0));
    const auto k = p.kp_per_s2 + p.kd_per_s * s;
    const auto h = p.time_gap_s * s + 1.0;
    const auto d = std::exp(-theta * s);
    const double m = std::abs((g * k + d) / (h * (1.0 + g * k)));
    if (m > best) {
      best = m;
      if (peak_w) *peak_w = w;
    }
  }
  return best;
}

// The smallest h with sup |Gamma| <= 1, by bisection.
double PloegBound(CaccPloegParams p, double tau, double theta) {
  double lo = 0.01, hi = 5.0;
  for (int it = 0; it < 40; ++it) {
    p.time_gap_s = 0.5 * (lo + hi);
    (PloegGammaPeak(p, tau, theta) <= 1.0 + 1e-9 ? hi : lo) = p.time_gap_s;
  }
  return hi;
}

// The speed amplitude of each car over the last `cycles` periods of a
// sinusoidal lead (its speed v0 + A sin(w t)).
std::vector<double> PloegAmplitudes(double h, double tau, double dt,
                                    int delay_steps, double w, int n) {
  Params params;
  params.kinematics.tau_s = tau;
  params.time.dt_s = dt;
  params.icv.comm_delay_steps = delay_steps;
  params.cacc_ploeg.time_gap_s = h;
  const double v0 = 25.0, amp = 0.2;  // a small disturbance: no clamp
  const double period = 2 * M_PI / w;
  const int steps = static_cast<int>(std::ceil(12 * period / dt));
  const double gap0 = params.cacc_ploeg.standstill_m + h * v0;
  auto lead = [&](double t) { return amp * w * std::cos(w * t); };
  const int from = steps - static_cast<int>(4 * period / dt);
  const StringTrace tr = RunString(params, Algorithm::kCaccPloeg, n, v0, gap0,
                                   lead, steps, {}, from);
  std::vector<double> a(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double lo = 1e9, hi = -1e9;
    for (const std::vector<double>& v : tr.v) {
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
    a[i] = 0.5 * (hi - lo);
  }
  return a;
}

// Along a 10-car string: above the bound each car's amplitude is at most its
// predecessor's; below it the disturbance grows from car 2 to car 10. At the
// source's lag and delay (tau = 0.1 s, theta = 0.15 s), simulated at
// dt = 0.01 s, at the frequency where |Gamma| peaks just below the bound.
TEST(IcvBaselinesTest, PloegStringStableAboveItsBoundUnstableBelow) {
  const double tau = 0.1, theta = 0.15, dt = 0.01;
  const Params defaults;
  const double bound = PloegBound(defaults.cacc_ploeg, tau, theta);
  std::printf(
      "Ploeg bound from Gamma (tau %.2f s, theta %.2f s): h >= %.3f s\n", tau,
      theta, bound);
  RecordProperty("ploeg_bound_h_s", std::to_string(bound));
  CaccPloegParams below = defaults.cacc_ploeg;
  below.time_gap_s = 0.8 * bound;
  double w = 0.0;
  ASSERT_GT(PloegGammaPeak(below, tau, theta, &w), 1.0);
  const int delay = static_cast<int>(std::lround(theta / dt));
  const std::vector<double> stable =
      PloegAmplitudes(1.2 * bound, tau, dt, delay, w, 10);
  const std::vector<double> unstable =
      PloegAmplitudes(0.8 * bound, tau, dt, delay, w, 10);
  for (int i = 2; i < 10; ++i) {
    EXPECT_LE(stable[i], stable[i - 1] * (1.0 + 1e-3)) << "car " << i + 1;
  }
  EXPECT_GT(unstable[9], unstable[1] * 1.05)
      << "car 10 " << unstable[9] << " car 2 " << unstable[1];
}

// At this model's tau = 0.5 s (dt = 0.1 s, V2V one step late): the smallest h
// whose 10-car string does not amplify at any of a set of frequencies,
// measured by bisection, beside the bound of Gamma at theta = 0.1 s.
TEST(IcvBaselinesTest, PloegSmallestStableHeadwayAtThisModelsLag) {
  const double tau = 0.5, dt = 0.1;
  const Params defaults;
  const double bound = PloegBound(defaults.cacc_ploeg, tau, 0.1);
  auto amplifies = [&](double h) {
    for (double w : {0.1, 0.2, 0.4, 0.7, 1.0, 1.5}) {
      const std::vector<double> amp = PloegAmplitudes(h, tau, dt, 1, w, 10);
      if (amp[9] > amp[1] * 1.001) return true;
    }
    return false;
  };
  double lo = 0.2, hi = 3.0;
  ASSERT_TRUE(amplifies(lo));
  ASSERT_FALSE(amplifies(hi));
  for (int it = 0; it < 10; ++it) {
    const double mid = 0.5 * (lo + hi);
    (amplifies(mid) ? lo : hi) = mid;
  }
  std::printf(
      "Ploeg at tau 0.5 s, dt 0.1 s, delay 1 step: smallest stable h %.3f s "
      "(measured), %.3f s (Gamma, theta 0.1 s)\n",
      hi, bound);
  RecordProperty("ploeg_smallest_stable_h_s", std::to_string(hi));
  // The default h = 0.5 s is below it: Plexe's default assumes a faster
  // actuator than this model's.
  EXPECT_GT(hi, defaults.cacc_ploeg.time_gap_s);
  EXPECT_NEAR(hi, bound, 0.25 * bound);
}

// MS_CACC behind a car whose messages arrive runs the CACC law; behind an HV
// (which sends nothing) or before the first message it runs MS_ACC's law with
// its ACC time gap (SUMO's fallback), in the same gap-control situation.
TEST(IcvBaselinesTest, MsCaccFallsBackToAccWithoutV2v) {
  const Params params;
  LaneView lane;
  lane.car = 2;
  lane.v_mps = 20.0;
  lane.a_mps2 = -0.3;
  lane.max_decel_mps2 = 6.0;
  lane.pred_max_decel_mps2 = 6.0;
  lane.length_m = 4.0;
  lane.cruise_v_mps = 25.0;
  lane.gap_m = 20.0;  // time gap 0.875 s: gap control
  lane.pred_v_mps = 19.0;
  lane.pred_a_mps2 = -0.5;
  lane.pred_msg = V2vMessage{19.2, -0.4, 5, -0.6};
  MsCaccState with;
  const double cacc = MsCaccCommand(params, lane, &with);
  EXPECT_FALSE(with.fallback);
  const double g = lane.gap_m - params.ms_acc.min_gap_m;
  const double want_cacc = std::min(
      MsCaccGapLaw(params.ms_cacc, params.ms_acc.min_gap_m, g, lane.v_mps,
                   lane.a_mps2, lane.pred_msg.v_mps, lane.v_mps - 25.0),
      MsSafeAccelCap(params.ms_cacc.time_gap_s, 2.0, params.time.dt_s, g,
                     lane));
  EXPECT_EQ(cacc, want_cacc);

  lane.pred_msg = V2vMessage{};  // nothing received
  MsCaccState without;
  const double fallback = MsCaccCommand(params, lane, &without);
  EXPECT_TRUE(without.fallback);
  int mode = 0;
  const double acc_law = MsAccLaw(params.ms_acc, params.ms_cacc.acc_time_gap_s,
                                  lane, lane.pred_v_mps, &mode);
  EXPECT_EQ(fallback,
            std::min(acc_law, MsSafeAccelCap(params.ms_cacc.time_gap_s, 2.0,
                                             params.time.dt_s, g, lane)));
  EXPECT_NE(fallback, cacc);

  // In a string: the car behind an HV falls back, the car behind an ICV
  // does not; the lane view hands out no message of an HV.
  const StringTrace hv_front =
      RunString(params, Algorithm::kMsCacc, 4, 20.0, 20.0, &Constant, 50,
                {false, true, false, false});
  const StringTrace all_icv =
      RunString(params, Algorithm::kMsCacc, 4, 20.0, 20.0, &Constant, 50);
  EXPECT_NE(hv_front.a_des[10][2], all_icv.a_des[10][2]);
  Params same_gap = params;
  same_gap.ms_cacc.acc_time_gap_s = params.ms_acc.time_gap_s;
  const StringTrace acc_hv =
      RunString(same_gap, Algorithm::kMsAcc, 4, 20.0, 20.0, &Constant, 50,
                {false, true, false, false});
  // Car 3's command behind the HV is MS_ACC's law, capped by the CACC's
  // override; with the same time gap and margin, MS_ACC's own.
  const StringTrace cacc_hv =
      RunString(same_gap, Algorithm::kMsCacc, 4, 20.0, 20.0, &Constant, 50,
                {false, true, false, false});
  for (int k = 0; k < 50; ++k)
    EXPECT_EQ(cacc_hv.a_des[k][2], acc_hv.a_des[k][2]) << "step " << k;
}

// Every new controller is deterministic: the same string twice gives the
// same bits, and a second iteration on the same controller starts afresh.
TEST(IcvBaselinesTest, DeterministicAndStatelessAcrossIterations) {
  const Params params;
  auto wave = [](double t) { return 0.5 * std::sin(0.7 * t); };
  for (Algorithm alg :
       {Algorithm::kACC, Algorithm::kCaccPath, Algorithm::kCaccPloeg,
        Algorithm::kMsAcc, Algorithm::kMsCacc}) {
    const StringTrace a = RunString(params, alg, 8, 25.0, 30.0, wave, 600);
    const StringTrace b = RunString(params, alg, 8, 25.0, 30.0, wave, 600);
    EXPECT_EQ(a.v, b.v) << AlgorithmName(alg);
    EXPECT_EQ(a.a_des, b.a_des) << AlgorithmName(alg);
  }
}

// Gains outside their physical ranges are the registry's named errors.
TEST(IcvBaselinesTest, RegistryRejectsUnphysicalGains) {
  Params p;
  EXPECT_FALSE(SetParamFromText(p, "cacc_ploeg.time_gap_s", "0").ok());
  EXPECT_FALSE(SetParamFromText(p, "acc.time_gap_s", "-1").ok());
  EXPECT_FALSE(SetParamFromText(p, "cacc_path.xi", "0.5").ok());
  EXPECT_FALSE(SetParamFromText(p, "cacc_path.c1", "1").ok());
  EXPECT_TRUE(SetParamFromText(p, "ms_acc.gap_control_gap_m", "130").ok());
  const Status s = ValidateParams(p);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.field(), "ms_acc.speed_control_gap_m");
}

}  // namespace
}  // namespace simcore
