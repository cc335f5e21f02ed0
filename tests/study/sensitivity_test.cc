// The sensitivity planning shared by the CLI and the server
// (study/sensitivity.h): the steps (integers by 1, one-sided at a range edge),
// the one-at-a-time sweep they become (its points, values and parameters),
// and integer sweep values written as integers.
#include "study/sensitivity.h"

#include <gtest/gtest.h>

#include "simcore/param_registry.h"

namespace platoonlab::study {
namespace {

std::vector<const simcore::ParamInfo*> Keys(std::vector<std::string> names) {
  std::vector<const simcore::ParamInfo*> keys;
  EXPECT_TRUE(ResolveSensitivityKeys(names, "keys", true, &keys).ok());
  return keys;
}

TEST(SensitivityPlanTest, StepsAreTenPercentOrOneAndOneSidedAtAnEdge) {
  simcore::Params base;
  base.icv.comm_delay_steps = 0;
  const auto steps = PlanSensitivity(
      base, Keys({"hv.reaction_time_s.mean", "icv.comm_delay_steps"}));
  ASSERT_EQ(steps.size(), 2u);
  const double rt = base.hv.reaction_time_s.mean;
  ASSERT_TRUE(steps[0].down && steps[0].up);
  EXPECT_NEAR(*steps[0].down, 0.9 * rt, 1e-12);
  EXPECT_NEAR(*steps[0].up, 1.1 * rt, 1e-12);
  EXPECT_TRUE(steps[0].note.empty());
  EXPECT_FALSE(steps[1].down);
  ASSERT_TRUE(steps[1].up);
  EXPECT_EQ(*steps[1].up, 1.0);
  EXPECT_NE(steps[1].note.find("one-sided: down"), std::string::npos);
}

TEST(SensitivityPlanTest, TheOneAtATimeSweepMovesOneKeyPerPoint) {
  simcore::Params base;
  base.icv.comm_delay_steps = 0;
  const auto steps = PlanSensitivity(
      base, Keys({"hv.reaction_time_s.mean", "icv.comm_delay_steps"}));
  const std::vector<SweepAxis> sweep = SensitivitySweep(steps);
  ASSERT_TRUE(OneAtATime(sweep));
  // The base, the reaction time down and up, the delay up.
  ASSERT_EQ(SweepPoints(sweep), 4);
  const double rt = base.hv.reaction_time_s.mean;
  const double expect_rt[4] = {rt, *steps[0].down, *steps[0].up, rt};
  const double expect_cd[4] = {0, 0, 0, 1};
  for (int64_t i = 0; i < 4; ++i) {
    const auto values = SweepValuesAt(sweep, i);
    ASSERT_EQ(values.size(), 2u);
    EXPECT_EQ(values[0].second, expect_rt[i]) << i;
    EXPECT_EQ(values[1].second, expect_cd[i]) << i;
    const simcore::Params p = ParamsAtSweepPoint(base, sweep, i);
    EXPECT_EQ(p.hv.reaction_time_s.mean, expect_rt[i]) << i;
    EXPECT_EQ(p.icv.comm_delay_steps, expect_cd[i]) << i;
    EXPECT_EQ(FindSweepPoint(sweep, values), i);
  }
  // Back from the stored form, with the same notes.
  std::vector<SensitivityStep> back;
  ASSERT_TRUE(StepsFromSweep(sweep, &back).ok());
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].note, steps[1].note);
  EXPECT_EQ(back[0].down, steps[0].down);
  EXPECT_EQ(back[1].up, steps[1].up);
  std::vector<SweepAxis> read;
  ASSERT_TRUE(SweepFromJsonText(SweepToJsonText(sweep), &read).ok());
  EXPECT_TRUE(OneAtATime(read));
  EXPECT_EQ(SweepPoints(read), 4);
  // A grid sweep is not a sensitivity study's.
  EXPECT_FALSE(
      StepsFromSweep({{"hv.reaction_time_s.mean", {1.0}}}, &back).ok());
}

TEST(SensitivityPlanTest, KeysAreNamedInErrors) {
  std::vector<const simcore::ParamInfo*> keys;
  simcore::Status s = ResolveSensitivityKeys(
      {"hv.reaction_time_s.mean", "hv.nope"}, "keys", true, &keys);
  EXPECT_EQ(s.field(), "keys[1]");
  EXPECT_NE(s.message().find("hv.nope"), std::string::npos);
  s = ResolveSensitivityKeys({"hv.reaction"}, "--keys", false, &keys);
  EXPECT_EQ(s.field(), "--keys");
  EXPECT_NE(s.message().find("is a choice"), std::string::npos);
  ASSERT_TRUE(ResolveSensitivityKeys({}, "keys", true, &keys).ok());
  EXPECT_EQ(keys.size(), DefaultSensitivityKeys().size());
}

TEST(SweepValueJsonTest, IntegerParametersAreWrittenAsIntegers) {
  EXPECT_EQ(SweepValueJson("icv.comm_delay_steps", 2.0).dump(), "2");
  EXPECT_EQ(SweepValueJson("hv.reaction_time_s.mean", 1.0).dump(), "1.0");
  EXPECT_EQ(SweepToJsonText({{"icv.comm_delay_steps", {0, 1, 5}}}),
            R"([{"key":"icv.comm_delay_steps","values":[0,1,5]}])");
}

}  // namespace
}  // namespace platoonlab::study
