// The points rule (study/points.h): a study's MPRs closer than the filters'
// tolerance are refused, and a filter names exactly the point it gives.
#include "study/points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "study/study_spec.h"

namespace platoonlab::study {
namespace {

TEST(PointsTest, CloserThanTheToleranceIsRefusedNamingBothAndTheTolerance) {
  const std::vector<std::vector<double>> refused = {
      {0.5, 0.5000000000001},
      {5e-324, 0},
      {0.2, 0.7, 0.2 + 0.5 * kPointTolerance},
      {1, std::nextafter(1.0, 0.0)},
  };
  for (const std::vector<double>& mprs : refused) {
    Status s = CheckMprList(mprs, "mpr");
    ASSERT_FALSE(s.ok()) << mprs.front();
    EXPECT_EQ(s.field(), "mpr");
    EXPECT_NE(s.message().find("1e-09"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(" and "), std::string::npos) << s.message();
  }
  Status s = CheckMprList({0.5, 0.5000000000001}, "mpr");
  EXPECT_NE(s.message().find("0.5 and 0.5000000000001"), std::string::npos)
      << s.message();
  s = CheckMprList({5e-324, 0}, "mpr");
  EXPECT_NE(s.message().find("5e-324 and 0"), std::string::npos) << s.message();
  // The same value twice keeps its own message.
  s = CheckMprList({0.3, 0.1, 0.3}, "mpr");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("0.3 is listed twice"), std::string::npos)
      << s.message();
  // The CLI's text form goes through the same rule.
  std::vector<double> parsed;
  s = ParseMprText("0.5,0.5000000000001", "--mpr", &parsed);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.field(), "--mpr");
}

TEST(PointsTest, PointsTheToleranceApartAreKeptAndEachFilterNamesItsOwn) {
  const std::vector<double> mprs = {0.5, 0.5 + 2 * kPointTolerance, 0.0,
                                    kPointTolerance, 1.0};
  ASSERT_TRUE(CheckMprList(mprs, "mpr").ok());
  std::vector<double> range;
  ASSERT_TRUE(MprRange(0, 1, 0.001, "mpr", &range).ok());
  ASSERT_TRUE(CheckMprList(range, "mpr").ok());
  // Every stored point is named by its own value, and only by it.
  for (size_t i = 0; i < mprs.size(); ++i)
    EXPECT_EQ(FindPoint(mprs, mprs[i]), static_cast<int>(i)) << mprs[i];
  for (size_t i = 0; i < range.size(); ++i)
    EXPECT_EQ(FindPoint(range, range[i]), static_cast<int>(i));
  // A value within the tolerance of two points names the nearer one.
  EXPECT_EQ(FindPoint(mprs, 0.5 + 1.2 * kPointTolerance), 1);
  EXPECT_EQ(FindPoint(mprs, 0.5 + 0.8 * kPointTolerance), 0);
  EXPECT_EQ(FindPoint(mprs, 0.25), -1);
  EXPECT_EQ(FindPoint(mprs, std::numeric_limits<double>::quiet_NaN()), -1);
}

}  // namespace
}  // namespace platoonlab::study
