// The claims evaluator on hand-made per-iteration records: each verdict is
// reached by records built for it.
#include "study/claims.h"

#include <gtest/gtest.h>

#include <functional>

namespace platoonlab::study {
namespace {

constexpr int kN = 200;  // iterations per hand-made point

// A point whose iteration j has the crashes crashes_of(j) returns.
PointRecords MakePoint(
    const std::string& algorithm, double mpr,
    const std::function<std::vector<CrashOutcome>(int)>& crashes_of,
    int n = kN) {
  PointRecords p{algorithm, mpr, {}};
  for (int j = 0; j < n; ++j) {
    IterationOutcome it;
    it.crashes_list = crashes_of(j);
    it.crashes = static_cast<int>(it.crashes_list.size());
    for (const CrashOutcome& c : it.crashes_list)
      it.energy_loss_j += c.energy_loss_j;
    p.iterations.push_back(std::move(it));
  }
  return p;
}

auto Every(int period, int car, double energy_j) {
  return [=](int j) {
    return j % period == 0 ? std::vector<CrashOutcome>{{car, energy_j}}
                           : std::vector<CrashOutcome>{};
  };
}
auto None() {
  return [](int) { return std::vector<CrashOutcome>{}; };
}

const Json& ClaimById(const Json& doc, const std::string& id) {
  for (const Json& c : doc["claims"]) {
    if (c["id"] == id) return c;
  }
  static const Json missing;
  ADD_FAILURE() << "no claim " << id;
  return missing;
}

TEST(ClaimsTest, DocumentHasTheSchemaAndEveryClaim) {
  const Json doc = EvaluateClaims(ClaimsInput{11, {}});
  EXPECT_EQ(doc["schema"], "platoonlab.claims/1");
  ASSERT_EQ(doc["claims"].size(), 14u);
  for (const Json& c : doc["claims"]) {
    for (const char* key :
         {"id", "text", "source", "paper", "metric", "verdict", "evidence"})
      EXPECT_TRUE(c.contains(key)) << c["id"] << " lacks " << key;
    // Nothing to evaluate: every claim is not covered.
    EXPECT_EQ(c["verdict"], "not_covered") << c["id"];
  }
}

TEST(ClaimsTest, DbRiseReachesPassFailPartialAndNotCovered) {
  // Rises: a crash every 2nd iteration at MPR 0, every iteration at 0.1.
  ClaimsInput rise{11,
                   {MakePoint("DB", 0, Every(2, 3, 1000)),
                    MakePoint("DB", 0.1, Every(1, 3, 2000))}};
  const Json pass = ClaimById(EvaluateClaims(rise), "1");
  EXPECT_EQ(pass["verdict"], "pass") << pass.dump(1);
  EXPECT_EQ(pass["readings"]["any_crash_probability"]["verdict"], "pass");
  // Falls: the same points swapped in MPR.
  ClaimsInput fall{11,
                   {MakePoint("DB", 0.1, Every(2, 3, 1000)),
                    MakePoint("DB", 0, Every(1, 3, 2000))}};
  EXPECT_EQ(ClaimById(EvaluateClaims(fall), "1")["verdict"], "fail");
  // Equal records: no difference either way.
  ClaimsInput same{11,
                   {MakePoint("DB", 0, Every(2, 3, 1000)),
                    MakePoint("DB", 0.1, Every(2, 3, 1000))}};
  EXPECT_EQ(ClaimById(EvaluateClaims(same), "1")["verdict"], "partial");
  // The crash rate rises, the energy falls: one part passes, one fails.
  ClaimsInput mixed{11,
                    {MakePoint("DB", 0, Every(2, 3, 9000)),
                     MakePoint("DB", 0.1, Every(1, 3, 100))}};
  const Json m = ClaimById(EvaluateClaims(mixed), "1");
  EXPECT_EQ(m["verdict"], "partial");
  EXPECT_EQ(m["evidence"]["parts"][0]["verdict"], "pass");
  EXPECT_EQ(m["evidence"]["parts"][1]["verdict"], "fail");
  ClaimsInput missing{11, {MakePoint("DB", 0, Every(2, 3, 1000))}};
  EXPECT_EQ(ClaimById(EvaluateClaims(missing), "1")["verdict"], "not_covered");
}

TEST(ClaimsTest, ReadingsCanDisagree) {
  // Crash rate rises (two crashes instead of one), share of platoons with a
  // crash does not (both crash in every iteration).
  auto two = [](int) {
    return std::vector<CrashOutcome>{{2, 1000}, {3, 1000}};
  };
  ClaimsInput in{
      11, {MakePoint("DB", 0, Every(1, 2, 1000)), MakePoint("DB", 0.1, two)}};
  const Json c = ClaimById(EvaluateClaims(in), "1");
  EXPECT_EQ(c["verdict"], "pass");
  EXPECT_EQ(c["readings"]["crash_rate"]["verdict"], "pass");
  EXPECT_EQ(c["readings"]["any_crash_probability"]["verdict"], "partial");
}

TEST(ClaimsTest, TkedNoCrashAtMprOne) {
  auto verdict = [](const PointRecords& p) {
    return ClaimById(EvaluateClaims(ClaimsInput{11, {p}}), "5")["verdict"];
  };
  EXPECT_EQ(verdict(MakePoint("TKED", 1, None())), "pass");
  EXPECT_EQ(verdict(MakePoint("TKED", 1, Every(kN, 2, 100))),
            "partial");  // one crash: its CI reaches 0
  EXPECT_EQ(verdict(MakePoint("TKED", 1, Every(2, 2, 100))), "fail");
}

TEST(ClaimsTest, EnergyPerCrashIsComparedAsARatio) {
  // Per crash: TKED 1 kJ, SD and SMC 5 kJ (SMC crashes twice as often), DB
  // 10 kJ; the iterations vary, so the intervals have a width.
  auto point = [](const std::string& a, int period, double kj) {
    return MakePoint(a, 0.2, [=](int j) {
      return j % period == 0
                 ? std::vector<CrashOutcome>{{2 + j % 7, kj * (900 + j % 200)}}
                 : std::vector<CrashOutcome>{};
    });
  };
  ClaimsInput in{11,
                 {point("DB", 3, 10), point("SD", 3, 5), point("SMC", 2, 5),
                  point("TKED", 3, 1)}};
  const Json c = ClaimById(EvaluateClaims(in), "6");
  EXPECT_EQ(c["verdict"], "pass") << c.dump(1);
  const Json& cmp = c["evidence"]["parts"][0]["comparisons"][0];
  EXPECT_EQ(cmp["what"], "DB@0.2 - TKED@0.2");
  // DB's 10 kJ vs TKED's 1 kJ at the same weights: 9 x 999.5 / 1000.
  EXPECT_NEAR(cmp["estimate"].get<double>(), 9 * 0.9995, 0.05);
  // Holm widens the interval of all but the least significant comparison.
  EXPECT_LT(cmp["ci95_holm"][0].get<double>(), cmp["ci95"][0].get<double>());
}

TEST(ClaimsTest, AboutEquallyPassesOnEqualRecordsAndFailsOnADifference) {
  // MPR 0.2: every algorithm crashes alike at cars 2-5.
  auto alike = [](int j) {
    return std::vector<CrashOutcome>{{2 + j % 4, 1000}};
  };
  ClaimsInput in{11,
                 {MakePoint("DB", 0.2, alike), MakePoint("SD", 0.2, alike),
                  MakePoint("SMC", 0.2, alike), MakePoint("TKED", 0.2, alike)}};
  const Json c = ClaimById(EvaluateClaims(in), "10");
  EXPECT_EQ(c["evidence"]["parts"][0]["verdict"], "pass") << c.dump(1);
  // SD and TKED have no crash at cars 9-11: "almost none" passes.
  EXPECT_EQ(c["evidence"]["parts"][2]["verdict"], "pass");
  // DB crashes at car 2 in every iteration: no longer about equal.
  in.points[0] = MakePoint("DB", 0.2, Every(1, 2, 1000));
  const Json d = ClaimById(EvaluateClaims(in), "10");
  EXPECT_EQ(d["evidence"]["parts"][0]["verdict"], "fail");
}

TEST(ClaimsTest, FrontToBackAndSteeperCurve) {
  // SD and TKED: front cars crash, back cars crash less; the MPR-1 point has
  // no crash and is left out.
  auto front = [](int j) {
    std::vector<CrashOutcome> v{{2, 1000}};
    if (j % 3 == 0) v.push_back({8, 500});
    return v;
  };
  ClaimsInput in{
      11,
      {MakePoint("SD", 0, front), MakePoint("SD", 0.5, Every(2, 2, 10)),
       MakePoint("SD", 1, None()), MakePoint("TKED", 0, front),
       MakePoint("TKED", 1, None())}};
  const Json doc = EvaluateClaims(in);
  const Json& c8 = ClaimById(doc, "8");
  EXPECT_EQ(c8["verdict"], "pass") << c8.dump(1);
  EXPECT_EQ(c8["evidence"]["parts"][0]["notes"].size(), 2u);
  // SD: 1.33 crashes at MPR 0, 0.5 at 0.5, 0 at 1: falls by 0.83 then 0.5.
  const Json& c13 = ClaimById(doc, "13");
  EXPECT_EQ(c13["evidence"]["parts"][1]["verdict"], "pass") << c13.dump(1);
  EXPECT_EQ(ClaimById(doc, "14")["verdict"], "info");
  EXPECT_NEAR(
      ClaimById(doc, "14")["evidence"]["numbers"][0]["value"].get<double>(),
      (1 + 1.0 / 3) / 10, 1e-3);
}

}  // namespace
}  // namespace platoonlab::study
