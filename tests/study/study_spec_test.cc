#include "study/study_spec.h"

#include <gtest/gtest.h>

namespace platoonlab::study {
namespace {

TEST(MprTest, RangeGivesExactTenths) {
  std::vector<double> m;
  ASSERT_TRUE(ParseMprText("0:1:0.1", "--mpr", &m).ok());
  ASSERT_EQ(m.size(), 11u);
  const double tenths[] = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5,
                           0.6, 0.7, 0.8, 0.9, 1.0};
  for (int i = 0; i < 11; ++i) EXPECT_EQ(m[i], tenths[i]) << i;
  ASSERT_TRUE(ParseMprText("0.2:0.8:0.3", "--mpr", &m).ok());
  EXPECT_EQ(m, (std::vector<double>{0.2, 0.5, 0.8}));
  ASSERT_TRUE(ParseMprText("0,0.2,0.5", "--mpr", &m).ok());
  EXPECT_EQ(m, (std::vector<double>{0.0, 0.2, 0.5}));
}

TEST(MprTest, BadInputNamesFieldAndRange) {
  std::vector<double> m;
  Status s = ParseMprText("0:1.5:0.1", "--mpr", &m);
  EXPECT_EQ(s.field(), "--mpr.to");
  EXPECT_NE(s.message().find("[0, 1]"), std::string::npos);
  EXPECT_EQ(ParseMprText("0:1:0", "--mpr", &m).field(), "--mpr.step");
  EXPECT_EQ(ParseMprText("0:1:-0.1", "--mpr", &m).field(), "--mpr.step");
  EXPECT_EQ(ParseMprText("1:0:0.1", "--mpr", &m).field(), "--mpr.to");
  EXPECT_FALSE(ParseMprText("-0.1", "--mpr", &m).ok());
  EXPECT_FALSE(ParseMprText("0.5,0.5", "--mpr", &m).ok());
  EXPECT_FALSE(ParseMprText("a,b", "--mpr", &m).ok());
  EXPECT_FALSE(ParseMprText("0:1", "--mpr", &m).ok());
  EXPECT_FALSE(
      ParseMprText("0:1:0.0000001", "--mpr", &m).ok());  // too many points
}

TEST(AlgorithmListTest, ParsesAndRejects) {
  std::vector<simcore::Algorithm> a;
  ASSERT_TRUE(ParseAlgorithmList("SD,DB,SMC,TKED", "--algorithms", &a).ok());
  EXPECT_EQ(a.size(), 4u);
  Status s = ParseAlgorithmList("SD,XX", "--algorithms", &a);
  EXPECT_EQ(s.field(), "--algorithms");
  EXPECT_NE(s.message().find("XX"), std::string::npos);
  EXPECT_FALSE(ParseAlgorithmList("SD,SD", "--algorithms", &a).ok());
  EXPECT_FALSE(ParseAlgorithmList("sd", "--algorithms", &a).ok());
  EXPECT_FALSE(ParseAlgorithmList("", "--algorithms", &a).ok());
}

TEST(LimitsTest, IterationsAndSeed) {
  EXPECT_FALSE(CheckIterations(0, "iterations").ok());
  EXPECT_TRUE(CheckIterations(1, "iterations").ok());
  EXPECT_TRUE(CheckIterations(kMaxIterationsPerPoint, "iterations").ok());
  EXPECT_FALSE(CheckIterations(kMaxIterationsPerPoint + 1, "iterations").ok());
  EXPECT_FALSE(CheckSeed(-1, "seed").ok());
}

}  // namespace
}  // namespace platoonlab::study
