// The seams new models plug into: the algorithm and driver catalogues
// (simcore/catalogue.h), the per-lane kernels of the per-car controllers, the
// paper's driver model as pure functions (hv_paper.h) and the V2V channel.
#include "simcore/catalogue.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "controller.h"
#include "db_controller.h"
#include "driver.h"
#include "hv_driver.h"
#include "hv_paper.h"
#include "lane_view.h"
#include "sd_controller.h"
#include "simcore/models.h"
#include "simcore/param_registry.h"
#include "simcore/simulation.h"
#include "smc_controller.h"
#include "test_platoons.h"
#include "v2v_channel.h"

namespace simcore {
namespace {

using testing::CarSpec;
using testing::MakePlatoon;

TEST(AlgorithmCatalogueTest, OneRowPerAlgorithmInTheOrderOfTheirValues) {
  const auto rows = AlgorithmCatalogue();
  ASSERT_EQ(rows.size(), std::size(kAlgorithms));
  std::set<std::string> names;
  const Params params;
  for (size_t i = 0; i < rows.size(); ++i) {
    const AlgorithmInfo& row = rows[i];
    EXPECT_EQ(row.algorithm, kAlgorithms[i]);
    EXPECT_EQ(&AlgorithmInfoOf(row.algorithm), &row);
    EXPECT_STREQ(AlgorithmName(row.algorithm), row.name);
    EXPECT_STREQ(AlgorithmDescription(row.algorithm), row.description);
    ASSERT_TRUE(ParseAlgorithm(row.name).has_value()) << row.name;
    EXPECT_EQ(*ParseAlgorithm(row.name), row.algorithm);
    EXPECT_TRUE(names.insert(row.name).second) << "duplicate " << row.name;
    EXPECT_GT(std::string(row.description).size(), 10u);
    EXPECT_NE(MakeController(row.algorithm, params), nullptr) << row.name;
    EXPECT_GE(row.cost_weight(params), 1.0) << row.name;
    EXPECT_GE(row.controller_bytes(params), 0) << row.name;
    // Every prefix names at least one registry key.
    for (std::string_view prefix : row.param_prefixes) {
      bool any = false;
      for (const ParamInfo& p : ParamRegistry())
        any = any || p.key.starts_with(prefix);
      EXPECT_TRUE(any) << row.name << ": " << prefix;
    }
    EXPECT_EQ(ParamKeysOf(row).size() > 0, !row.param_prefixes.empty());
  }
  EXPECT_FALSE(ParseAlgorithm("sd").has_value());
  EXPECT_FALSE(ParseAlgorithm("").has_value());
}

TEST(AlgorithmCatalogueTest, SlowClassIsTheOneThatCostsMore) {
  // The chunk size class follows the cost weight: every slow algorithm
  // weighs more than every fast one.
  const Params params;
  double fast_max = 0.0, slow_min = INFINITY;
  for (const AlgorithmInfo& row : AlgorithmCatalogue()) {
    const double w = row.cost_weight(params);
    if (row.chunk_size_class == ChunkSizeClass::kSlow) {
      slow_min = std::min(slow_min, w);
    } else {
      fast_max = std::max(fast_max, w);
    }
  }
  EXPECT_GT(slow_min, 10.0 * fast_max);
}

TEST(AlgorithmCatalogueTest, TkedWeightAndMemoryGrowWithTheHorizon) {
  Params params;
  const AlgorithmInfo& tked = AlgorithmInfoOf(Algorithm::kTKED);
  const double w = tked.cost_weight(params);
  const int64_t bytes = tked.controller_bytes(params);
  params.tked.horizon_s = 8.0;
  EXPECT_GT(tked.cost_weight(params), w);
  EXPECT_GT(tked.controller_bytes(params), bytes);
  EXPECT_EQ(AlgorithmInfoOf(Algorithm::kSD).controller_bytes(params), 0);
}

TEST(DriverCatalogueTest, HvModelChoicesAreTheCatalogueRows) {
  const ParamInfo* info = FindParam("hv.model");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->kind, ParamKind::kChoice);
  EXPECT_TRUE(info->omitted_at_default);
  const auto rows = DriverModelCatalogue();
  ASSERT_EQ(info->choices.size(), rows.size());
  const Params params;
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(info->choices[i], rows[i].name);
    EXPECT_EQ(static_cast<size_t>(rows[i].model), i);
    EXPECT_EQ(&DriverModelInfoOf(rows[i].model), &rows[i]);
    EXPECT_NE(rows[i].make_driver(params), nullptr);
  }
  EXPECT_EQ(info->FormatValue(info->DefaultValue()), "paper");
  Params p;
  EXPECT_TRUE(SetParamFromText(p, "hv.model", "paper").ok());
  const Status bad = SetParamFromText(p, "hv.model", "krauss");
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.field(), "hv.model");
  EXPECT_NE(bad.message().find("'krauss'"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("paper"), std::string::npos) << bad.message();
}

// A step's world of four cars, random but fixed by the seed.
struct World {
  Platoon platoon;
  std::vector<double> x, v, a, v_prev;
  std::vector<VehicleType> type;
  std::vector<V2vMessage> msg;
  StepView view;
  explicit World(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<CarSpec> cars;
    for (int i = 0; i < 4; ++i) {
      cars.push_back(CarSpec{1000 + 1000 * u(rng), 3.5 + 2 * u(rng),
                             4 + 3 * u(rng), 5 + 40 * u(rng)});
    }
    platoon = MakePlatoon(28.0, cars);
    x = platoon.x0_m;
    for (int i = 0; i < 4; ++i) {
      x[i] += 6 * u(rng) - 3;
      v.push_back(15 + 15 * u(rng));
      a.push_back(-6 + 8 * u(rng));
      v_prev.push_back(v.back() + 0.2 * u(rng));
      msg.push_back(
          V2vMessage{v.back() + u(rng), a.back() - u(rng), 3, a.back()});
      type.push_back(i == 0 ? VehicleType::kLeader : VehicleType::kICV);
    }
    view.step = 4;
    view.n = 4;
    view.x_m = x.data();
    view.v_mps = v.data();
    view.a_mps2 = a.data();
    view.v_prev_mps = v_prev.data();
    view.type = type.data();
    view.platoon = &platoon;
    view.msg = msg.data();
    view.lead_v_msg_mps = msg[0].v_mps;
    view.lead_a_msg_mps2 = msg[0].a_mps2;
    view.lead_brake_received = u(rng) < 0.7;
  }
};

TEST(LaneViewTest, CarriesWhatTheCarSeesAndItsPredecessorsMessage) {
  const World w(3);
  for (int i = 1; i < 4; ++i) {
    const LaneView lane = MakeLaneView(w.view, i);
    EXPECT_EQ(lane.car, i);
    EXPECT_EQ(lane.step, 4);
    EXPECT_EQ(lane.v_mps, w.v[i]);
    EXPECT_EQ(lane.pred_v_mps, w.v[i - 1]);
    EXPECT_EQ(lane.pred_a_mps2, w.a[i - 1]);
    EXPECT_EQ(lane.gap_m,
              BumperGap(w.x[i - 1], w.x[i], w.platoon.length_m[i - 1]));
    EXPECT_EQ(lane.initial_gap_m, w.platoon.gap_m[i]);
    EXPECT_EQ(lane.max_decel_mps2, w.platoon.max_decel_mps2[i]);
    EXPECT_EQ(lane.pred_msg.v_mps, w.msg[i - 1].v_mps);
    EXPECT_EQ(lane.pred_msg.a_mps2, w.msg[i - 1].a_mps2);
    EXPECT_EQ(lane.pred_msg.sent_step, 3);
    EXPECT_EQ(lane.lead_msg.v_mps, w.msg[0].v_mps);
    EXPECT_EQ(lane.lead_brake_received, w.view.lead_brake_received);
  }
}

// The per-lane kernels are the paper's equations on the lane's values, and
// the catalogue's controllers run them over every ICV of the step.
TEST(LaneKernelTest, CatalogueControllersRunTheEquationsPerLane) {
  const Params params;
  const std::vector<int> icvs = {1, 2, 3};
  for (unsigned seed = 0; seed < 50; ++seed) {
    const World w(seed);
    for (Algorithm alg : {Algorithm::kDB, Algorithm::kSD, Algorithm::kSMC}) {
      std::unique_ptr<Controller> c = MakeController(alg, params);
      std::vector<double> a_des(4, 99.0);
      c->Decide(w.view, icvs, a_des.data());
      EXPECT_EQ(a_des[0], 99.0);  // the lead is not an ICV
      for (int i : icvs) {
        const Platoon& p = w.platoon;
        const double gap = BumperGap(w.x[i - 1], w.x[i], p.length_m[i - 1]);
        double want = 0.0;
        if (alg == Algorithm::kDB) {
          want = w.view.lead_brake_received && w.v[i] > 0.0
                     ? -p.max_decel_mps2[i]
                     : 0.0;
        } else if (alg == Algorithm::kSD) {
          want = SdDesiredAccel(params.sd, gap, w.v[i], w.v[i - 1],
                                p.max_decel_mps2[i]);
        } else {
          SmcInput in{p.gap_m[i] - gap, w.v[i] - w.v[i - 1],
                      w.a[i - 1],       w.msg[0].a_mps2,
                      w.v[i],           w.msg[0].v_mps};
          want = SmcDesiredAccel(params.smc, in);
        }
        EXPECT_EQ(a_des[i], want) << AlgorithmName(alg) << " car " << i;
      }
    }
  }
}

TEST(V2vChannelTest, EveryCarsMessageArrivesTheDelayLate) {
  for (int delay : {0, 1, 3}) {
    V2vChannel ch;
    ch.Begin(3, delay, 20.0);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(ch.received()[i].v_mps, 20.0);
      EXPECT_EQ(ch.received()[i].a_mps2, 0.0);
      EXPECT_EQ(ch.received()[i].sent_step, -1);
    }
    for (int k = 0; k < 10; ++k) {
      const double v[3] = {30.0 - k, 31.0 - k, 32.0 - k};
      const double a[3] = {-1.0 * k, -2.0 * k, -3.0 * k};
      const double u[3] = {0.5 * k, 0.25 * k, 0.125 * k};
      ch.Send(k, v, a, u);
      for (int i = 0; i < 3; ++i) {
        const V2vMessage& m = ch.received()[i];
        if (k < delay) {
          EXPECT_EQ(m.sent_step, -1);
          EXPECT_EQ(m.v_mps, 20.0);
          EXPECT_EQ(m.a_mps2, 0.0);
        } else {
          EXPECT_EQ(m.sent_step, k - delay);
          EXPECT_EQ(m.v_mps, 30.0 + i - (k - delay)) << delay << " " << k;
          EXPECT_EQ(m.a_mps2, -(i + 1.0) * (k - delay));
          EXPECT_EQ(m.u_mps2, 0.5 / (1 << i) * (k - delay));
        }
      }
    }
  }
}

TEST(HvPaperTest, BrakeLightReadingsAndLoomingCue) {
  Params params;
  hv_paper::Settings s = hv_paper::SettingsOf(params);
  ASSERT_TRUE(s.commanded_lights);
  EXPECT_TRUE(hv_paper::BrakeLightsOn(s, 0.0, -0.01));
  EXPECT_FALSE(hv_paper::BrakeLightsOn(s, -3.0, 0.0));
  params.hv.brake_lights = BrakeLights::kActual;
  s = hv_paper::SettingsOf(params);
  EXPECT_TRUE(hv_paper::BrakeLightsOn(s, -0.51, 0.0));
  EXPECT_FALSE(hv_paper::BrakeLightsOn(s, -0.5, -9.0));
  // Looming: W dv / s^2 against the threshold; off at 0.
  EXPECT_FALSE(hv_paper::Looming(s, 1.0, 10.0));
  s.looming_radps = 0.1;
  EXPECT_TRUE(hv_paper::Looming(s, 10.0, 6.0));   // 1.8 * 6 / 100 = 0.108
  EXPECT_FALSE(hv_paper::Looming(s, 10.0, 5.0));  // 0.09
  EXPECT_FALSE(hv_paper::Looming(s, 0.0, -1.0));  // opening
  EXPECT_TRUE(hv_paper::Looming(s, -0.1, 0.01));  // closed and closing
  // The clock: the predecessor's lights first, else looming.
  // Gap 50 m, closing 1 m/s: below the threshold; gap 1 m, closing 9: above.
  hv_paper::LaneState lane;
  hv_paper::SenseCue(s, 7, -1, 50.0, 0.0, 0.0, 0.0, 1.0, &lane);
  EXPECT_EQ(lane.cue_step, -1);
  hv_paper::SenseCue(s, 8, 5, 50.0, 0.0, 0.0, 0.0, 1.0, &lane);
  EXPECT_EQ(lane.cue_step, 5);
  hv_paper::SenseCue(s, 9, 2, 1.0, 0.0, 0.0, 0.0, 9.0, &lane);
  EXPECT_EQ(lane.cue_step, 5);  // started once
  EXPECT_FALSE(hv_paper::Reacting(10, 5, 6));
  EXPECT_TRUE(hv_paper::Reacting(11, 5, 6));
  EXPECT_FALSE(hv_paper::Reacting(100, -1, 0));
  EXPECT_EQ(hv_paper::Command(0.8, {false, 10.0, 20.0}), 0.0);
  EXPECT_EQ(hv_paper::Command(0.8, {true, 10.0, 20.0}),
            HvDesiredAccel(0.8, 10.0, 20.0));
}

// The driver the simulator makes through the catalogue is the paper's model:
// a simulated HV's a_des is hv_paper::Command on what it sensed.
TEST(HvPaperTest, SimulatedHvFollowsTheModelFunctions) {
  Params params;
  const Platoon p = MakePlatoon(
      25.0, {CarSpec{1500, 4, 6.0}, CarSpec{1200, 4.5, 7.0, 20.0, 0.7, 0.9},
             CarSpec{1800, 5, 6.5, 25.0, 1.2, 0.6}});
  Simulator sim(params);
  IterationRecord rec;
  std::vector<TraceSample> trace;
  sim.RunPlatoon(Algorithm::kSD, p, 0, 0, &rec, &trace);
  const int n = 3;
  std::unique_ptr<Driver> driver = MakeDriver(params);
  driver->BeginIteration(p);
  std::vector<double> a_des_prev(n, 0.0), v_prev(n, p.v0_mps);
  int checked = 0;
  for (size_t k = 0; (k + 2) * n <= trace.size(); ++k) {
    std::vector<double> x(n), v(n), a(n);
    for (int i = 0; i < n; ++i) {
      x[i] = trace[k * n + i].x_m;
      v[i] = trace[k * n + i].v_mps;
      a[i] = trace[k * n + i].a_mps2;
    }
    driver->Sense(static_cast<int>(k), x.data(), v.data(), a.data(),
                  a_des_prev.data());
    const std::vector<int> hvs = {1, 2};
    std::vector<double> a_des(n, 0.0);
    driver->Decide(static_cast<int>(k), hvs, a_des.data());
    for (int i : hvs) {
      const int rt =
          hv_paper::ReactionSteps(p.reaction_time_s[i], params.time.dt_s);
      const double want = hv_paper::Command(
          p.sensitivity_per_s[i],
          {hv_paper::Reacting(static_cast<int>(k), driver->cue_steps()[i], rt),
           v_prev[i - 1], v_prev[i]});
      EXPECT_EQ(a_des[i], want) << "k " << k << " car " << i + 1;
      // The simulator's a_des of that step, clamped.
      const double clamped =
          std::clamp(want, -p.max_decel_mps2[i], params.kinematics.a_max_mps2);
      EXPECT_EQ(trace[(k + 1) * n + i].a_des_mps2, clamped);
      checked += want != 0.0;
    }
    for (int i = 0; i < n; ++i) {
      a_des_prev[i] = trace[(k + 1) * n + i].a_des_mps2;
      v_prev[i] = v[i];
    }
  }
  EXPECT_GT(checked, 10);  // the HVs reacted
}

}  // namespace
}  // namespace simcore
