// Hand-computed values of the model's formulas: eqs. (3)-(4), (7), (13)-(16).
#include "simcore/models.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace simcore {
namespace {

TEST(SdTest, PredecessorNotSlowerGivesZero) {
  SdParams sd;  // T_thw = 1 s, eps = 1 m
  EXPECT_EQ(SdDesiredAccel(sd, 5.0, 20.0, 20.0, 6.0), 0.0);  // v_pred == v
  EXPECT_EQ(SdDesiredAccel(sd, 5.0, 20.0, 25.0, 6.0), 0.0);  // v_pred > v
}

TEST(SdTest, InsideSafeDistanceBrakesFully) {
  SdParams sd;
  // s_safe = 1 * 30 + 1 = 31 m; s = 31 m is inside (s <= s_safe).
  EXPECT_EQ(SdDesiredAccel(sd, 31.0, 30.0, 20.0, 6.5), -6.5);
  EXPECT_EQ(SdDesiredAccel(sd, 10.0, 30.0, 20.0, 6.5), -6.5);
}

TEST(SdTest, Eq4) {
  SdParams sd;
  // (20^2 - 30^2) / (2 (50 - 31)) = -500 / 38.
  EXPECT_DOUBLE_EQ(SdDesiredAccel(sd, 50.0, 30.0, 20.0, 6.0), -500.0 / 38.0);
  sd.time_headway_s = 2.0;
  sd.eps_m = 0.0;
  // s_safe = 20 m: (9 - 100) / (2 * 10).
  EXPECT_DOUBLE_EQ(SdDesiredAccel(sd, 30.0, 10.0, 3.0, 6.0), -91.0 / 20.0);
}

TEST(SmcTest, Eq7) {
  SmcParams smc;  // C = 0.7, omega_n = 0.8, xi = 1 -> xi + sqrt(xi^2 - 1) = 1
  SmcInput in{2.0, 1.5, -3.0, -5.0, 25.0, 24.0};
  // (1-C) a_pred + C a_lead - (2 xi - C) w de - C w (v - v_lead) - w^2 e
  const double expected = 0.3 * -3.0 + 0.7 * -5.0 - (2.0 - 0.7) * 0.8 * 1.5 -
                          0.7 * 0.8 * (25.0 - 24.0) - 0.64 * 2.0;
  EXPECT_DOUBLE_EQ(SmcDesiredAccel(smc, in), expected);
  smc.xi = 1.25;  // sqrt(1.5625 - 1) = 0.75 -> q = 2
  smc.c = 0.5;
  smc.omega_n_radps = 1.0;
  const double expected2 =
      0.5 * -3.0 + 0.5 * -5.0 - (2.5 - 0.5 * 2.0) * 1.5 - 2.0 * 0.5 * 1.0 - 2.0;
  EXPECT_DOUBLE_EQ(SmcDesiredAccel(smc, in), expected2);
}

TEST(KinematicsTest, Eq13UsesOldSpeedAndAcceleration) {
  CarState s{100.0, 20.0, -2.0};
  Integrate(0.1, 0.5, -6.0, &s);
  EXPECT_DOUBLE_EQ(s.x_m, 102.0);                       // x += v dt (old v)
  EXPECT_DOUBLE_EQ(s.v_mps, 19.8);                      // v += a dt (old a)
  EXPECT_DOUBLE_EQ(s.a_mps2, 0.8 * -2.0 + 0.2 * -6.0);  // first-order lag
}

TEST(KinematicsTest, StopRule) {
  CarState s{0.0, 0.3, -5.0};
  Integrate(0.1, 0.5, -5.0, &s);
  EXPECT_DOUBLE_EQ(s.x_m, 0.03);
  EXPECT_EQ(s.v_mps, 0.0);   // 0.3 - 0.5 < 0 -> 0
  EXPECT_EQ(s.a_mps2, 0.0);  // stopped with a < 0 -> 0
  // A stopped car may still accelerate forward.
  CarState t{0.0, 0.0, 0.0};
  Integrate(0.1, 0.5, 2.0, &t);
  EXPECT_EQ(t.v_mps, 0.0);
  EXPECT_DOUBLE_EQ(t.a_mps2, 0.4);
}

TEST(CollisionTest, PerfectlyInelasticByHand) {
  // m1 = 1000 at 10 m/s, m2 = 3000 at 18 m/s, C_R = 0: common speed 16 m/s.
  CollisionOutcome c = Collide(1000.0, 10.0, 3000.0, 18.0, 0.0);
  EXPECT_DOUBLE_EQ(c.v_pred_mps, 16.0);
  EXPECT_DOUBLE_EQ(c.v_follower_mps, 16.0);
  // 0.5 (1000*100 + 3000*324 - 4000*256) = 24000 J.
  EXPECT_DOUBLE_EQ(c.energy_loss_j, 24000.0);
}

TEST(CollisionTest, MomentumConservedEnergyLossNonNegative) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> mass(900, 2500), speed(0, 35),
      cr(0, 1);
  for (int k = 0; k < 2000; ++k) {
    const double m1 = mass(gen), m2 = mass(gen), v1 = speed(gen);
    const double v2 = v1 + speed(gen) * 0.5;  // follower faster
    const double r = k == 0 ? 0.0 : (k == 1 ? 1.0 : cr(gen));
    CollisionOutcome c = Collide(m1, v1, m2, v2, r);
    const double p0 = m1 * v1 + m2 * v2;
    EXPECT_NEAR(m1 * c.v_pred_mps + m2 * c.v_follower_mps, p0,
                1e-9 * std::abs(p0));
    const double e0 = 0.5 * (m1 * v1 * v1 + m2 * v2 * v2);
    EXPECT_GE(c.energy_loss_j, -1e-9 * e0) << "C_R " << r;
    // Eq. (16) in closed form: (1 - C_R^2) mu (v2 - v1)^2 / 2.
    const double mu = m1 * m2 / (m1 + m2);
    EXPECT_NEAR(c.energy_loss_j, 0.5 * (1 - r * r) * mu * (v2 - v1) * (v2 - v1),
                1e-6 * e0);
  }
}

TEST(CollisionTest, ElasticLosesNothing) {
  CollisionOutcome c = Collide(1200.0, 12.0, 2000.0, 20.0, 1.0);
  EXPECT_NEAR(c.energy_loss_j, 0.0, 1e-6);
  EXPECT_LT(c.v_follower_mps, c.v_pred_mps);  // they separate
}

}  // namespace
}  // namespace simcore
