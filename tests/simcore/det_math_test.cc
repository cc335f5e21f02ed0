// The deterministic log and power (simcore/src/det_math.h): special values,
// the fast path against the accurate one over the inputs the random stream
// produces, and the power against exact cases.
#include "det_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rng.h"

namespace simcore {
namespace {

TEST(DetLogTest, SpecialValues) {
  EXPECT_EQ(DetLog(1.0), 0.0);
  EXPECT_FALSE(std::signbit(DetLog(1.0)));
  EXPECT_EQ(DetLog(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(DetLog(-0.0), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(DetLog(-1.0)));
  EXPECT_TRUE(std::isnan(DetLog(std::nan(""))));
  EXPECT_EQ(DetLog(std::numeric_limits<double>::infinity()),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(DetLog(2.0), 0x1.62e42fefa39efp-1);  // log 2 correctly rounded
  EXPECT_EQ(DetLog(0.5), -0x1.62e42fefa39efp-1);
  // Subnormal and extreme arguments: log(2^-1074) = -1074 log 2.
  EXPECT_DOUBLE_EQ(DetLog(std::numeric_limits<double>::denorm_min()),
                   -1074 * 0x1.62e42fefa39efp-1);
  EXPECT_DOUBLE_EQ(DetLog(std::numeric_limits<double>::max()),
                   709.782712893383973096);
}

// The fast path returns the accurate path's rounding whenever it answers:
// over the polar method's s = u^2 + v^2, near 1 from both sides, and over
// random exponents.
TEST(DetLogTest, FastPathAgreesWithAccuratePath) {
  Rng rng(12345);
  int checked = 0;
  for (int i = 0; i < 400000; ++i) {
    const double u = 2.0 * rng.Uniform01() - 1.0;
    const double v = 2.0 * rng.Uniform01() - 1.0;
    const double s = u * u + v * v;
    if (!(s > 0.0 && s < 1.0)) continue;
    ASSERT_EQ(DetLog(s), DetLogAccurate(s)) << std::hexfloat << s;
    ++checked;
  }
  EXPECT_GT(checked, 300000);
  for (int i = 0; i < 100000; ++i) {
    const double near = 1.0 + (rng.Uniform01() - 0.5) * 0x1p-6;
    ASSERT_EQ(DetLog(near), DetLogAccurate(near)) << std::hexfloat << near;
    const double wide = std::ldexp(1.0 + rng.Uniform01(),
                                   static_cast<int>(rng.Below(2000)) - 1000);
    ASSERT_EQ(DetLog(wide), DetLogAccurate(wide)) << std::hexfloat << wide;
  }
}

// Within half an ulp of the libm's result plus its own error: the two agree
// to the last bit nearly always, and never differ by more than one ulp.
TEST(DetLogTest, WithinOneUlpOfLibm) {
  Rng rng(7);
  int differ = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double x = std::ldexp(0.5 + 0.5 * rng.Uniform01(),
                                static_cast<int>(rng.Below(60)) - 50);
    const double ours = DetLog(x);
    const double libm = std::log(x);
    if (ours != libm) {
      ++differ;
      ASSERT_EQ(std::nextafter(libm, ours), ours) << std::hexfloat << x;
    }
  }
  EXPECT_LT(differ, kN / 1000);
}

TEST(DetPowIntTest, ExactAndRounded) {
  EXPECT_EQ(DetPowInt(2.0, 10), 1024.0);
  EXPECT_EQ(DetPowInt(2.0, -3), 0.125);
  EXPECT_EQ(DetPowInt(1.5, 0), 1.0);
  EXPECT_EQ(DetPowInt(-3.0, 3), -27.0);
  EXPECT_EQ(DetPowInt(10.0, 22), 1e22);  // exact in double
  EXPECT_EQ(DetPowInt(10.0, -5), 1e-5);  // correctly rounded
  EXPECT_EQ(DetPowInt(10.0, 23), 1e23);  // 10^23 is not a double
  // The sketch's gamma over its range of bucket indices, against libm's pow:
  // within one ulp, equal but for the few cases near a rounding boundary
  // (where glibc's pow, 0.52 ulp at worst, is the one that misrounds: checked
  // against exact rational powers when this test was written).
  const double gamma = (1.0 + 5e-4) / (1.0 - 5e-4);
  int differ = 0;
  for (int i = -20000; i <= 20000; ++i) {
    const double ours = DetPowInt(gamma, i);
    const double libm = std::pow(gamma, i);
    if (ours != libm) {
      ++differ;
      ASSERT_EQ(std::nextafter(libm, ours), ours) << i;
    }
  }
  EXPECT_LT(differ, 100);
}

}  // namespace
}  // namespace simcore
