// The study domain: status words (an API contract), the iteration total, and
// plans rebuilt from stored rows.
#include "study/study_status.h"

#include <gtest/gtest.h>

#include "study/request_hash.h"
#include "study/study_plan.h"
#include "study/study_row.h"

namespace platoonlab::study {
namespace {

TEST(StudyStatusTest, WordsAreTheApiContract) {
  EXPECT_STREQ(Name(StudyStatus::kAccepted), "accepted");
  EXPECT_STREQ(Name(StudyStatus::kRunning), "running");
  EXPECT_STREQ(Name(StudyStatus::kSuccessful), "successful");
  EXPECT_STREQ(Name(StudyStatus::kFailed), "failed");
  EXPECT_STREQ(Name(StudyStatus::kDismissed), "dismissed");
  EXPECT_EQ(StudyStatusList(),
            "accepted, running, successful, failed, dismissed");
}

TEST(StudyStatusTest, ParseReadsBackEveryNameAndNothingElse) {
  for (StudyStatus s : kAllStudyStatuses)
    EXPECT_EQ(ParseStudyStatus(Name(s)), s);
  EXPECT_FALSE(ParseStudyStatus("Running"));
  EXPECT_FALSE(ParseStudyStatus(""));
  EXPECT_FALSE(ParseStudyStatus("runningx"));
}

TEST(StudyStatusTest, ActiveIsAcceptedOrRunning) {
  EXPECT_TRUE(IsActive(StudyStatus::kAccepted));
  EXPECT_TRUE(IsActive(StudyStatus::kRunning));
  EXPECT_FALSE(IsActive(StudyStatus::kSuccessful));
  EXPECT_FALSE(IsActive(StudyStatus::kFailed));
  EXPECT_FALSE(IsActive(StudyStatus::kDismissed));
}

StudySpec ThreeByTwo() {
  StudySpec spec;
  spec.name = "three algorithms x two MPRs";
  spec.algorithms = {simcore::Algorithm::kSD, simcore::Algorithm::kDB,
                     simcore::Algorithm::kTKED};
  spec.mprs = {0.0, 0.5};
  spec.iterations = 7;
  spec.seed = 9;
  return spec;
}

TEST(StudyPlanTest, IterationTotalCountsEveryPoint) {
  EXPECT_EQ(IterationsTotal(ThreeByTwo()), 42);
  EXPECT_EQ(NewStudyRow(ThreeByTwo(), "alice", "now").iterations_total, 42);
}

TEST(StudyPlanTest, PlanFromNewRowGivesTheSpecBack) {
  StudySpec spec = ThreeByTwo();
  spec.params.sd.time_headway_s = 1.7;
  StudyRow row = NewStudyRow(spec, "alice", "2026-01-01T00:00:00Z");
  EXPECT_EQ(row.status, StudyStatus::kAccepted);
  row.id = 5;
  StudyPlan plan;
  ASSERT_TRUE(PlanFromRow(row, &plan).ok());
  EXPECT_EQ(plan.id, 5);
  EXPECT_EQ(plan.owner, "alice");
  EXPECT_EQ(plan.algorithms, spec.algorithms);
  EXPECT_EQ(plan.mprs, spec.mprs);
  EXPECT_EQ(plan.iterations, 7);
  EXPECT_EQ(plan.seed, 9);
  EXPECT_EQ(plan.params.sd.time_headway_s, 1.7);
  EXPECT_EQ(plan.points(), 6);
  // Point p is algorithm p / n_mprs at MPR p % n_mprs.
  EXPECT_EQ(plan.algorithm_of(3), simcore::Algorithm::kDB);
  EXPECT_EQ(plan.mpr_index_of(3), 1);
  EXPECT_EQ(plan.algorithm_of(4), simcore::Algorithm::kTKED);
}

TEST(StudyPlanTest, UnreadableRowIsCorruption) {
  StudyRow row = NewStudyRow(ThreeByTwo(), "alice", "now");
  row.config_json = "{not json";
  StudyPlan plan;
  const Status s = PlanFromRow(row, &plan);
  EXPECT_EQ(s.code(), Status::Code::kCorruption);
  row = NewStudyRow(ThreeByTwo(), "alice", "now");
  row.algorithms_json = "[\"XYZ\"]";
  EXPECT_EQ(PlanFromRow(row, &plan).code(), Status::Code::kCorruption);
}

TEST(RequestHashTest, SameRequestSameHashAnyChangeAnother) {
  const StudySpec a = ThreeByTwo();
  EXPECT_EQ(RequestHash(a), RequestHash(ThreeByTwo()));
  EXPECT_EQ(RequestHash(a).size(), 64u);
  StudySpec b = a;
  b.seed = 10;
  EXPECT_NE(RequestHash(a), RequestHash(b));
  b = a;
  b.params.crash.restitution = 0.3;
  EXPECT_NE(RequestHash(a), RequestHash(b));
}

}  // namespace
}  // namespace platoonlab::study
