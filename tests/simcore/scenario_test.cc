// Scenarios beyond the paper (docs/model.md section 11): ICV placement, a
// mixed fleet, the V2V channel's quality and the lead's manoeuvres.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "simcore/param_registry.h"
#include "simcore/platoon.h"
#include "simcore/simulation.h"
#include "v2v_channel.h"

namespace simcore {
namespace {

std::vector<int> IcvCars(const Platoon& p, int k) {
  std::vector<int> cars;
  const std::vector<VehicleType> types = p.Types(k);
  for (int i = 0; i < p.n; ++i)
    if (types[i] == VehicleType::kICV) cars.push_back(i + 1);
  return cars;
}

Params With(std::initializer_list<std::pair<const char*, const char*>> sets) {
  Params p;
  for (const auto& [key, value] : sets) {
    Status s = SetParamFromText(p, key, value);
    EXPECT_TRUE(s.ok()) << key << ": " << s.message();
  }
  Status s = ValidateParams(p);
  EXPECT_TRUE(s.ok()) << s.field() << ": " << s.message();
  return p;
}

TEST(IcvPlacementTest, FrontBackAndExplicitPutTheIcvsWhereAsked) {
  const Params front = With({{"icv.placement", "front"}});
  const Params back = With({{"icv.placement", "back"}});
  const Params listed =
      With({{"icv.placement", "explicit"}, {"icv.positions", "2,5,9"}});
  for (uint64_t it = 0; it < 50; ++it) {
    EXPECT_EQ(IcvCars(DrawPlatoon(front, 42, it), 3),
              (std::vector<int>{2, 3, 4}));
    EXPECT_EQ(IcvCars(DrawPlatoon(back, 42, it), 3),
              (std::vector<int>{9, 10, 11}));
    EXPECT_EQ(IcvCars(DrawPlatoon(listed, 42, it), 2),
              (std::vector<int>{2, 5}));
    EXPECT_EQ(IcvCars(DrawPlatoon(listed, 42, it), 3),
              (std::vector<int>{2, 5, 9}));
  }
}

TEST(IcvPlacementTest, SpreadIsEvenAndClusteredIsOneBlockAnywhere) {
  const Params spread = With({{"icv.placement", "spread"}});
  const Platoon p = DrawPlatoon(spread, 42, 0);
  // 10 followers: 2 ICVs at the middles of two stretches of 5 (followers 2
  // and 7 counted from 0: cars 4 and 9), 1 at the middle.
  EXPECT_EQ(IcvCars(p, 2), (std::vector<int>{4, 9}));
  EXPECT_EQ(IcvCars(p, 1), (std::vector<int>{7}));
  for (int k = 1; k <= 10; ++k) {
    const std::vector<int> cars = IcvCars(p, k);
    ASSERT_EQ(static_cast<int>(cars.size()), k);
    int lo = 100, hi = 0;
    for (size_t j = 1; j < cars.size(); ++j) {
      lo = std::min(lo, cars[j] - cars[j - 1]);
      hi = std::max(hi, cars[j] - cars[j - 1]);
    }
    if (k > 1) {
      EXPECT_LE(hi - lo, 1) << "k = " << k;
    }
  }

  const Params clustered = With({{"icv.placement", "clustered"}});
  const int k = 4, starts = 10 - k + 1, n = 7000;
  std::vector<int> count(12, 0);
  for (uint64_t it = 0; it < n; ++it) {
    const std::vector<int> cars = IcvCars(DrawPlatoon(clustered, 7, it), k);
    ASSERT_EQ(static_cast<int>(cars.size()), k);
    for (int j = 1; j < k; ++j) ASSERT_EQ(cars[j], cars[0] + j);
    ++count[cars[0]];
  }
  // Every start (cars 2..8) about equally often: 1000 each, sd ~29.
  for (int car = 2; car < 2 + starts; ++car)  // NOLINT
    EXPECT_NEAR(count[car], n / starts, 150) << "block at car " << car;
}

// The placement draws nothing from the paper's stream: the same platoons.
TEST(IcvPlacementTest, PlatoonsAreTheSameWhateverThePlacement) {
  const Params paper;
  for (const char* placement : {"front", "back", "spread", "clustered"}) {
    const Params other = With({{"icv.placement", placement}});
    for (uint64_t it = 0; it < 20; ++it) {
      const Platoon a = DrawPlatoon(paper, 42, it);
      const Platoon b = DrawPlatoon(other, 42, it);
      EXPECT_EQ(a.mass_kg, b.mass_kg);
      EXPECT_EQ(a.gap_m, b.gap_m);
      EXPECT_EQ(a.reaction_time_s, b.reaction_time_s);
      EXPECT_EQ(a.v0_mps, b.v0_mps);
    }
  }
}

TEST(IcvPlacementTest, PositionsOutsideThePlatoonAreRefusedByName) {
  Params p;
  ASSERT_TRUE(SetParamFromText(p, "icv.placement", "explicit").ok());
  ASSERT_TRUE(SetParamFromText(p, "icv.positions", "2,5,12").ok());
  Status s = ValidateParams(p);  // 11 cars
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.field(), "icv.positions");
  EXPECT_NE(s.message().find("car 12"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("2..11"), std::string::npos) << s.message();
  for (const char* bad : {"1,2", "2,x", "2,,3", "2,2", "2.5", "65"}) {
    s = SetParamFromText(p, "icv.positions", bad);
    EXPECT_FALSE(s.ok()) << bad;
    EXPECT_EQ(s.field(), "icv.positions") << bad;
  }
  Params none;
  ASSERT_TRUE(SetParamFromText(none, "icv.placement", "explicit").ok());
  EXPECT_EQ(ValidateParams(none).field(), "icv.positions");
  Params stray;
  ASSERT_TRUE(SetParamFromText(stray, "icv.positions", "3").ok());
  EXPECT_EQ(ValidateParams(stray).field(), "icv.positions");
}

TEST(FleetTest, SharesAndClassFiguresAreDrawnAsSpecified) {
  const Params paper;
  const Params mixed = With({{"fleet.truck_share", "0.3"}});
  const VehicleClassParams& truck = mixed.fleet.truck;
  int trucks = 0, cars = 0;
  double decel_sum = 0.0;
  for (uint64_t it = 0; it < 2000; ++it) {
    const Platoon a = DrawPlatoon(paper, 42, it);
    const Platoon b = DrawPlatoon(mixed, 42, it);
    EXPECT_EQ(a.icv_order, b.icv_order);  // independent of the placement
    EXPECT_EQ(a.v0_mps, b.v0_mps);
    for (int i = 0; i < b.n; ++i) {
      if (b.vehicle_class[i] == VehicleClass::kTruck) {
        ++trucks;
        decel_sum += b.max_decel_mps2[i];
        EXPECT_GE(b.mass_kg[i], truck.mass_kg.min);
        EXPECT_LE(b.mass_kg[i], truck.mass_kg.max);
        EXPECT_GE(b.length_m[i], truck.length_base_m);
        EXPECT_GE(b.max_decel_mps2[i], truck.max_decel_mps2.min);
        EXPECT_LE(b.max_decel_mps2[i], truck.max_decel_mps2.max);
      } else {
        ++cars;  // a car keeps the paper's draw
        EXPECT_EQ(a.mass_kg[i], b.mass_kg[i]);
        EXPECT_EQ(a.max_decel_mps2[i], b.max_decel_mps2[i]);
        EXPECT_EQ(a.reaction_time_s[i], b.reaction_time_s[i]);
      }
    }
  }
  const double share = static_cast<double>(trucks) / (trucks + cars);
  // 22,000 cars: sd of the share ~0.003.
  EXPECT_NEAR(share, 0.3, 0.015);
  EXPECT_NEAR(decel_sum / trucks, truck.max_decel_mps2.mean, 0.05);
  // The defaults draw nothing: every car a car.
  const Platoon d = DrawPlatoon(paper, 42, 0);
  for (VehicleClass c : d.vehicle_class) EXPECT_EQ(c, VehicleClass::kCar);
}

// DB at MPR 1 with every vehicle a truck: the lead and every ICV brake at
// their own (truck) maximum deceleration, about half a car's.
TEST(FleetTest, TrucksBrakeAtTheirOwnMaximumDeceleration) {
  const Params trucks = With({{"fleet.truck_share", "1"}});
  Simulator sim(trucks);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.Run(Algorithm::kDB, 1.0, 42, 5, &rec, &trace);
  const Platoon p = DrawPlatoon(trucks, 42, 5);
  const Platoon cars = DrawPlatoon(Params{}, 42, 5);
  int checked = 0;
  for (const TraceSample& s : trace) {
    const int i = s.car - 1;
    if (s.t_s < 0.5 || s.t_s > 2.0 || s.v_mps <= 0.5) continue;
    // From the step the brake event arrives (1 step late) while moving.
    EXPECT_DOUBLE_EQ(s.a_des_mps2, -p.max_decel_mps2[i]) << "car " << s.car;
    EXPECT_LT(p.max_decel_mps2[i], trucks.fleet.truck.max_decel_mps2.max);
    EXPECT_NE(p.max_decel_mps2[i], cars.max_decel_mps2[i]);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

V2vParams Quality(V2vLoss loss) {
  V2vParams q;
  q.loss = loss;
  return q;
}

TEST(V2vChannelTest, BernoulliLossRateIsAsAsked) {
  V2vParams q = Quality(V2vLoss::kBernoulli);
  q.loss_p = 0.2;
  V2vChannel ch;
  const int n = 5, steps = 20000;
  ch.Begin(n, 1, 30.0, q, 12345);
  std::vector<double> v(n, 30.0), a(n, 0.0), u(n, 0.0);
  std::vector<int> last(n, -1);
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < n; ++i) v[i] = 30.0 - 0.001 * k;
    ch.Send(k, v.data(), a.data(), u.data());
    for (int i = 0; i < n; ++i) {
      // Hold the last value: the held message never goes back, and a fresh
      // one is the message of k - 1.
      EXPECT_GE(ch.received()[i].sent_step, last[i]);
      last[i] = ch.received()[i].sent_step;
      if (ch.fresh()[i]) {
        EXPECT_EQ(last[i], k - 1);
        EXPECT_EQ(ch.received()[i].v_mps, 30.0 - 0.001 * (k - 1));
      }
    }
  }
  const double rate = static_cast<double>(ch.lost()) / (n * steps);
  // 100,000 messages: sd of the rate 0.0013; the tolerance is ~6 sd.
  EXPECT_NEAR(rate, 0.2, 0.008);
}

TEST(V2vChannelTest, GilbertElliottMeanBurstLengthIsOneOverPBadGood) {
  V2vParams q = Quality(V2vLoss::kGilbertElliott);
  q.ge_p_good_bad = 0.05;
  q.ge_p_bad_good = 0.25;  // bursts of 4 on average
  q.ge_loss_good = 0.0;
  q.ge_loss_bad = 1.0;
  V2vChannel ch;
  const int n = 4, steps = 50000;
  ch.Begin(n, 0, 30.0, q, 777);
  std::vector<double> v(n, 30.0), a(n, 0.0), u(n, 0.0);
  std::vector<int> run(n, 0);
  int64_t bursts = 0, lost = 0;
  for (int k = 0; k < steps; ++k) {
    ch.Send(k, v.data(), a.data(), u.data());
    for (int i = 0; i < n; ++i) {
      if (!ch.fresh()[i]) {
        ++run[i];
        ++lost;
      } else if (run[i] > 0) {
        ++bursts;
        run[i] = 0;
      }
    }
  }
  ASSERT_GT(bursts, 1000);
  const double mean_burst = static_cast<double>(lost) / bursts;
  // ~6,700 bursts, geometric (sd 3.5): se 0.04.
  EXPECT_NEAR(mean_burst, 4.0, 0.25);
  // Stationary share of the bad state: p_gb / (p_gb + p_bg) = 1/6.
  EXPECT_NEAR(static_cast<double>(ch.lost()) / (n * steps), 1.0 / 6.0, 0.015);
}

// A latency distribution with one value is the paper's fixed delay.
TEST(V2vChannelTest, DegenerateLatencyDistributionsAreTheFixedDelay) {
  const Params fixed = With({{"icv.comm_delay_steps", "3"}});
  const Params table =
      With({{"v2v.latency", "table"}, {"v2v.latency_table", "0,0,0,2"}});
  const Params uniform = With({{"v2v.latency", "uniform"},
                               {"v2v.latency_steps.min", "3"},
                               {"v2v.latency_steps.max", "3"}});
  for (Algorithm alg : {Algorithm::kDB, Algorithm::kSD, Algorithm::kSMC}) {
    for (uint64_t it = 0; it < 10; ++it) {
      const IterationRecord a = RunIteration(fixed, alg, 0.6, 42, it);
      const IterationRecord b = RunIteration(table, alg, 0.6, 42, it);
      const IterationRecord c = RunIteration(uniform, alg, 0.6, 42, it);
      EXPECT_EQ(a.min_gap_m, b.min_gap_m);
      EXPECT_EQ(a.energy_loss_j, b.energy_loss_j);
      EXPECT_EQ(a.min_gap_m, c.min_gap_m);
      EXPECT_EQ(a.steps, c.steps);
    }
  }
}

// DB on a channel that loses everything never hears of the lead's braking:
// its ICVs hold the last (initial) message and do not brake.
TEST(V2vChannelTest, DbWithoutTheBrakeEventDoesNotBrake) {
  const Params lossy = With({{"v2v.loss", "bernoulli"}, {"v2v.loss_p", "1"}});
  Simulator sim(lossy);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.Run(Algorithm::kDB, 1.0, 42, 0, &rec, &trace);
  for (const TraceSample& s : trace)
    if (s.type == VehicleType::kICV) {
      EXPECT_EQ(s.a_des_mps2, 0.0);
    }
  Simulator paper{Params{}};
  trace.clear();
  paper.Run(Algorithm::kDB, 1.0, 42, 0, &rec, &trace);
  bool braked = false;
  for (const TraceSample& s : trace)
    braked = braked || (s.type == VehicleType::kICV && s.a_des_mps2 < 0.0);
  EXPECT_TRUE(braked);
}

// The lead's speed over one iteration (trace of car 1).
std::vector<TraceSample> LeadTrace(const Params& params) {
  Simulator sim(params);
  IterationRecord rec;
  std::vector<TraceSample> trace, lead;
  sim.Run(Algorithm::kSD, 0.0, 42, 1, &rec, &trace);
  for (const TraceSample& s : trace)
    if (s.car == 1) lead.push_back(s);
  return lead;
}

TEST(LeadManoeuvreTest, StopSlowToAndPulse) {
  const double v0 = DrawPlatoon(Params{}, 42, 1).v0_mps;
  std::vector<TraceSample> stop = LeadTrace(Params{});
  EXPECT_LT(stop.back().v_mps, 1e-3);

  const std::vector<TraceSample> slow = LeadTrace(With(
      {{"lead.manoeuvre", "slow_to"}, {"lead.slow_to_kmh", "54"}}));  // 15 m/s
  EXPECT_NEAR(slow.back().t_s, 60.0, 1e-9);  // never all stopped
  EXPECT_NEAR(slow.back().v_mps, 15.0, 0.3);
  double v_min = v0;
  for (const TraceSample& s : slow) v_min = std::min(v_min, s.v_mps);
  EXPECT_GT(v_min, 14.5);

  const std::vector<TraceSample> pulse =
      LeadTrace(With({{"lead.manoeuvre", "pulse"},
                      {"lead.pulse_decel_mps2", "4"},
                      {"lead.pulse_s", "2"}}));
  // The lag keeps the integral of a: the speed falls by 4 x 2 m/s.
  EXPECT_NEAR(pulse.back().v_mps, v0 - 8.0, 0.05);
  for (const TraceSample& s : pulse) {
    const double t_cmd = s.t_s - 0.1;  // a sample after step k holds its a_des
    if (s.t_s > 0.0 && t_cmd < 1.95) {
      EXPECT_EQ(s.a_des_mps2, -4.0) << s.t_s;
    }
    if (t_cmd > 2.05) {
      EXPECT_EQ(s.a_des_mps2, 0.0) << s.t_s;
    }
  }
}

TEST(LeadManoeuvreTest, StopAndGoIsASinusoid) {
  const std::vector<TraceSample> wave =
      LeadTrace(With({{"lead.manoeuvre", "stop_and_go"},
                      {"lead.wave_amplitude_mps2", "1.5"},
                      {"lead.wave_period_s", "12"}}));
  const double v0 = wave.front().v_mps;
  const double A = 1.5, T = 12.0;
  double v_min = v0;
  for (const TraceSample& s : wave) {
    if (s.t_s > 0.0) {
      const double t_cmd = s.t_s - 0.1;
      EXPECT_NEAR(s.a_des_mps2, -A * std::sin(2 * std::numbers::pi * t_cmd / T),
                  1e-9);
    }
    if (s.t_s <= T) v_min = std::min(v_min, s.v_mps);
  }
  // Without the lag, v = v0 - A T / (2 pi) (1 - cos(2 pi t / T)): the trough
  // A T / pi below v0 at T / 2; the lag (tau = 0.5 s) shifts and damps it
  // slightly.
  EXPECT_NEAR(v_min, v0 - A * T / std::numbers::pi, 0.2);
  const TraceSample& at_2t =
      wave[static_cast<size_t>(std::lround(2 * T / 0.1))];
  EXPECT_NEAR(at_2t.v_mps, v0, 0.2);
}

TEST(LeadManoeuvreTest, ProfileIsPiecewiseLinear) {
  Params p = With({});
  p.lead.manoeuvre = LeadManoeuvre::kProfile;
  p.lead.profile_t_s = {0.0, 2.0, 4.0};
  p.lead.profile_a_mps2 = {-3.0, -3.0, 0.0};
  ASSERT_TRUE(ValidateParams(p).ok());
  const std::vector<TraceSample> lead = LeadTrace(p);
  const double v0 = lead.front().v_mps;
  double area = 0.0;  // of the commands, each held over its step
  for (const TraceSample& s : lead) {
    if (s.t_s == 0.0) continue;
    const double t = s.t_s - 0.1;
    const double want = t <= 2.0 ? -3.0 : t >= 4.0 ? 0.0 : -3.0 + 1.5 * (t - 2);
    EXPECT_NEAR(s.a_des_mps2, want, 1e-12) << t;
    area += 0.1 * want;
  }
  // The area: 2 x 3 + 2 x 3 / 2 = 9 m/s, held per step 9.15 (the ramp
  // sampled at the start of each step); the lag keeps it.
  EXPECT_NEAR(area, -9.15, 1e-9);
  EXPECT_NEAR(lead.back().v_mps, v0 + area, 0.02);
}

TEST(LeadManoeuvreTest, ProfilesAreValidated) {
  Params p;
  p.lead.manoeuvre = LeadManoeuvre::kProfile;
  EXPECT_EQ(ValidateParams(p).field(), "lead_profile");  // required
  p.lead.profile_t_s = {0.0, 1.0};
  p.lead.profile_a_mps2 = {-1.0};
  EXPECT_EQ(ValidateParams(p).field(), "lead_profile");
  p.lead.profile_a_mps2 = {-1.0, -30.0};
  EXPECT_EQ(ValidateParams(p).field(), "lead_profile.a_mps2");
  p.lead.profile_t_s = {1.0, 1.0};
  p.lead.profile_a_mps2 = {-1.0, -1.0};
  EXPECT_EQ(ValidateParams(p).field(), "lead_profile.t_s");
  p.lead.profile_t_s.assign(kMaxLeadProfilePoints + 1, 0.0);
  for (size_t i = 0; i < p.lead.profile_t_s.size(); ++i)
    p.lead.profile_t_s[i] = 0.01 * i;
  p.lead.profile_a_mps2.assign(kMaxLeadProfilePoints + 1, -1.0);
  Status s = ValidateParams(p);
  EXPECT_EQ(s.field(), "lead_profile");
  EXPECT_NE(s.message().find("at most"), std::string::npos);
  Params stray;
  stray.lead.profile_t_s = {0.0};
  stray.lead.profile_a_mps2 = {-1.0};
  EXPECT_EQ(ValidateParams(stray).field(), "lead_profile");
}

TEST(InitialSpeedTest, NormalInitialSpeedIsClampedAndKeepsThePlatoon) {
  const Params normal = With({{"platoon.v0_distribution", "normal"},
                              {"platoon.v0_kmh.mean", "105"},
                              {"platoon.v0_kmh.sd", "10"}});
  double sum = 0.0;
  const int n = 4000;
  for (uint64_t it = 0; it < n; ++it) {
    const Platoon a = DrawPlatoon(Params{}, 42, it);
    const Platoon b = DrawPlatoon(normal, 42, it);
    EXPECT_GE(b.v0_mps, 100.0 / 3.6 - 1e-12);
    EXPECT_LE(b.v0_mps, 110.0 / 3.6 + 1e-12);
    EXPECT_EQ(a.mass_kg, b.mass_kg);
    EXPECT_EQ(a.icv_order, b.icv_order);
    // Time headways: the same headways at the new speed.
    EXPECT_NEAR(b.gap_m[3] / b.v0_mps, a.gap_m[3] / a.v0_mps, 1e-12);
    sum += b.v0_mps;
  }
  EXPECT_NEAR(sum / n * 3.6, 105.0, 0.3);
}

}  // namespace
}  // namespace simcore
