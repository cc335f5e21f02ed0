// TKED's problem (docs/model.md section 5, docs/tked.md): the gradient of the
// predicted danger, the independence of separated runs of ICVs, the zero plan
// and the speed response of eq. (13). The problem alone, without NLopt.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "test_platoons.h"
#include "tked_problem.h"

namespace simcore {
namespace {

using testing::CarSpec;
using testing::MakePlatoon;

// A random mid-brake state of an n-car platoon: speeds, accelerations and gaps
// such that many pairs close in on each other over the horizon.
struct RandomState {
  Platoon platoon;
  std::vector<double> x, v, a;
  std::vector<VehicleType> type;
  StepView view;
};

RandomState MakeRandomState(std::mt19937_64& gen, int n) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<CarSpec> cars(n);
  for (CarSpec& c : cars) {
    c.mass_kg = 900.0 + 1600.0 * u01(gen);
    c.length_m = 3.5 + 2.0 * u01(gen);
    c.max_decel_mps2 = 4.0 + 3.0 * u01(gen);
    c.gap_m = 2.0 + 40.0 * u01(gen);
  }
  RandomState s;
  s.platoon = MakePlatoon(25.0, cars);
  s.x = s.platoon.x0_m;
  s.v.resize(n);
  s.a.resize(n);
  s.type.assign(n, VehicleType::kHV);
  s.type[0] = VehicleType::kLeader;
  for (int i = 0; i < n; ++i) {
    s.v[i] = 3.0 + 25.0 * u01(gen);
    s.a[i] = -6.0 + 7.0 * u01(gen);
  }
  s.view.n = n;
  s.view.x_m = s.x.data();
  s.view.v_mps = s.v.data();
  s.view.a_mps2 = s.a.data();
  s.view.type = s.type.data();
  s.view.platoon = &s.platoon;
  return s;
}

TEST(TkedProblemTest, AnalyticGradientMatchesFiniteDifferences) {
  Params params;
  TkedProblem problem(params);
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    RandomState s = MakeRandomState(gen, 11);
    // A random set of ICVs, solved as one group (non-adjacent ICVs included).
    std::vector<int> group;
    for (int i = 1; i < 11; ++i) {
      if (u01(gen) < 0.5) group.push_back(i);
    }
    if (group.empty()) continue;
    problem.Build(s.view, group);
    std::vector<double> lo, hi;
    problem.Bounds(&lo, &hi);
    const int dim = problem.dimension();
    std::vector<double> z(dim), grad(dim), dummy(dim);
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
    if (norm2 == 0.0) continue;  // no danger predicted for this draw
    EXPECT_LT(std::sqrt(diff2 / norm2), 1e-5) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 150);
}

TEST(TkedProblemTest, RunsOfIcvsSeparatedByAnHvAreIndependent) {
  // Cars outside a group are predicted open loop, so the cost of all ICVs is
  // the sum of the costs of the runs of adjacent ICVs (the controller solves
  // each run).
  Params params;
  TkedProblem problem(params);
  std::mt19937_64 gen(11);
  RandomState s = MakeRandomState(gen, 11);
  const std::vector<int> all = {2, 3, 5, 8, 9};  // runs {2,3}, {5}, {8,9}
  std::vector<double> z(all.size() * problem.blocks());
  std::uniform_real_distribution<double> u(-4.0, 1.5);
  for (double& zk : z) zk = u(gen);
  problem.Build(s.view, all);
  const double joint = problem.Cost(z.data(), nullptr);
  double split = 0.0;
  size_t offset = 0;
  for (std::vector<int> run : {std::vector<int>{2, 3}, {5}, {8, 9}}) {
    problem.Build(s.view, run);
    split += problem.Cost(z.data() + offset, nullptr);
    offset += run.size() * problem.blocks();
  }
  EXPECT_NEAR(joint, split, 1e-9 * std::abs(joint));
  EXPECT_GT(joint, 0.0);
}

TEST(TkedProblemTest, ZeroPlanIsOptimalExactlyWhenNoPairCloses) {
  Params params;
  TkedProblem problem(params);
  std::mt19937_64 gen(3);
  RandomState s = MakeRandomState(gen, 5);
  const std::vector<int> group = {2, 3};
  // Steady state: equal speeds, no acceleration: no danger, a_des = 0 is
  // optimal.
  for (int i = 0; i < 5; ++i) {
    s.v[i] = 20.0;
    s.a[i] = 0.0;
  }
  problem.Build(s.view, group);
  EXPECT_TRUE(problem.ZeroPlanIsOptimal());
  std::vector<double> zero(problem.dimension(), 0.0), grad(problem.dimension());
  EXPECT_EQ(problem.Cost(zero.data(), grad.data()), 0.0);
  for (double g : grad) EXPECT_EQ(g, 0.0);
  // Car 5 (an HV behind the run) brakes: no pair of the run closes either.
  s.a[4] = -3.0;
  problem.Build(s.view, group);
  EXPECT_TRUE(problem.ZeroPlanIsOptimal());
  // Car 2 (the HV ahead of the run) brakes: pair (2, 3) closes.
  s.a[1] = -3.0;
  problem.Build(s.view, group);
  EXPECT_FALSE(problem.ZeroPlanIsOptimal());
  EXPECT_GT(problem.Cost(zero.data(), nullptr), 0.0);
}

TEST(TkedProblemTest, SpeedResponseIsEq13FromRest) {
  Params params;
  TkedProblem problem(params);
  ASSERT_EQ(problem.horizon_steps(), 20);
  ASSERT_EQ(problem.blocks(), 4);
  // a_des = 1 during the first step only: a(1) = dt / tau = 0.2, v(2) = 0.02.
  const Eigen::MatrixXd& s = problem.speed_response();
  EXPECT_DOUBLE_EQ(s(0, 0), 0.0);  // v(1) does not see a_des(0) yet
  // Sum over the blocks: a_des = 1 over the whole horizon.
  double v = 0.0, a = 0.0;
  for (int j = 0; j < 20; ++j) {
    v += a * 0.1;
    a = 0.8 * a + 0.2;
    EXPECT_NEAR(s.row(j).sum(), v, 1e-12) << j;
  }
}

}  // namespace
}  // namespace simcore
