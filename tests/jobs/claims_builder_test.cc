// The claims of a stored study (jobs/claims_builder.cc over a real SQLite
// file): what StudyStore::ReadClaimsInput reads back is exactly the simulator's
// records, so the stored document equals study::EvaluateClaims on the records
// in memory; a study is built once; Start() builds successful studies that
// have no claims yet; a stopped builder stores nothing.
#include "jobs/claims_builder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "jobs/chunk.h"
#include "jobs/local_runner.h"
#include "study/claims.h"
#include "study/clock.h"
#include "study/study_plan.h"

namespace platoonlab::jobs {
namespace {

using study::Json;

class ClaimsBuilderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/platoonlab-claims-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    ASSERT_TRUE(store::Writer::Open(dir_ + "/t.sqlite", &writer_).ok());
    reads_ = std::make_unique<store::ReadPool>(dir_ + "/t.sqlite");
  }
  void TearDown() override {
    writer_->Stop();
    std::filesystem::remove_all(dir_);
  }

  // Stores a study and commits its chunks (64 iterations, the last point
  // first, so that the stored order is not the computed one); the records of
  // each point as the evaluator takes them.
  int64_t StoreStudy(const study::StudySpec& spec, study::ClaimsInput* input) {
    study::StudyRow row = study::NewStudyRow(spec, "t", study::NowUtc());
    int64_t id = 0;
    EXPECT_TRUE(writer_
                    ->Run([&](store::StudyStore& st) {
                      return st.InsertStudy(row, &id);
                    })
                    .ok());
    row.id = id;
    study::StudyPlan plan;
    EXPECT_TRUE(study::PlanFromRow(row, &plan).ok());
    input->cars = plan.params.platoon.n_vehicles;
    input->points.assign(static_cast<size_t>(plan.points()), {});
    for (int p = plan.points() - 1; p >= 0; --p) {
      const simcore::Algorithm alg = plan.algorithm_of(p);
      const int m = plan.mpr_index_of(p);
      study::PointRecords& pr = input->points[static_cast<size_t>(p)];
      pr.algorithm = std::string(simcore::AlgorithmName(alg));
      pr.mpr = plan.mprs[static_cast<size_t>(m)];
      for (int64_t first = 0; first < plan.iterations; first += 64) {
        const int64_t count = std::min<int64_t>(64, plan.iterations - first);
        std::vector<simcore::IterationRecord> records;
        RunChunk(plan.params, alg, pr.mpr, plan.seed,
                 static_cast<uint64_t>(first), static_cast<uint64_t>(count),
                 &records);
        for (const auto& r : records)
          pr.iterations.push_back(study::OutcomeOf(r));
        auto write = MakeChunkWrite(id, p, alg, m, pr.mpr, std::move(records));
        store::ChunkOutcome outcome;
        EXPECT_TRUE(writer_
                        ->Run([&](store::StudyStore& st) {
                          return st.CommitChunk(write, study::NowUtc(),
                                                &outcome);
                        })
                        .ok());
        EXPECT_TRUE(outcome.written);
      }
    }
    return id;
  }

  std::optional<std::string> Stored(int64_t id) {
    std::optional<std::string> doc;
    EXPECT_TRUE(reads_
                    ->With([&](store::StudyStore& st) {
                      return st.GetClaims(id, &doc);
                    })
                    .ok());
    return doc;
  }

  std::string dir_;
  std::unique_ptr<store::Writer> writer_;
  std::unique_ptr<store::ReadPool> reads_;
  std::vector<std::string> log_;
};

TEST_F(ClaimsBuilderTest, StoredClaimsEqualTheEvaluatorOnTheRecordsInMemory) {
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kDB, simcore::Algorithm::kSD,
                     simcore::Algorithm::kSMC};
  spec.mprs = {0.0, 0.1, 0.2, 0.5, 0.8, 1.0};
  spec.iterations = 150;  // 64 + 64 + 22: chunks of several sizes
  spec.seed = 17;
  study::ClaimsInput input;
  const int64_t id = StoreStudy(spec, &input);
  size_t crashes = 0;
  for (const auto& p : input.points)
    for (const auto& it : p.iterations) crashes += it.crashes_list.size();
  ASSERT_GT(crashes, 100u);  // the comparison below has crash lists to read

  ClaimsBuilder builder(writer_.get(), reads_.get(),
                        [&](const std::string& line) { log_.push_back(line); });
  ASSERT_TRUE(builder.Build(id).ok());
  std::optional<std::string> text = Stored(id);
  ASSERT_TRUE(text);
  Json doc = Json::parse(*text);
  const Json provenance = doc["provenance"];
  doc.erase("provenance");
  EXPECT_EQ(doc.dump(), study::EvaluateClaims(input).dump());
  EXPECT_EQ(provenance["study"], id);
  EXPECT_EQ(provenance["seed"], 17);
  EXPECT_EQ(provenance["iterations"], 150);
  EXPECT_EQ(provenance["algorithms"], Json::parse(R"(["DB","SD","SMC"])"));
  EXPECT_EQ(provenance["config"]["platoon.n_vehicles"], 11);
  int decided = 0;
  for (const Json& c : doc["claims"]) decided += c["verdict"] != "not_covered";
  EXPECT_GE(decided, 3);

  // Once: a second Build finds the document and leaves it as it is.
  ASSERT_EQ(log_.size(), 1u);
  ASSERT_TRUE(builder.Build(id).ok());
  EXPECT_EQ(log_.size(), 1u);
  EXPECT_EQ(Stored(id), text);
}

TEST_F(ClaimsBuilderTest, StartBuildsSuccessfulStudiesWithoutClaimsOnly) {
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD};
  spec.mprs = {0.0, 1.0};
  spec.iterations = 40;
  study::ClaimsInput input;
  const int64_t done = StoreStudy(spec, &input);
  // An accepted study (no records): not built.
  study::StudyRow row = study::NewStudyRow(spec, "t", study::NowUtc());
  int64_t waiting = 0;
  ASSERT_TRUE(writer_
                  ->Run([&](store::StudyStore& st) {
                    return st.InsertStudy(row, &waiting);
                  })
                  .ok());
  ClaimsBuilder builder(writer_.get(), reads_.get(),
                        [&](const std::string& line) { log_.push_back(line); });
  // A stopped builder cuts its scan short and stores nothing.
  builder.Stop();
  EXPECT_EQ(builder.Build(done).code(), simcore::Status::Code::kCancelled);
  EXPECT_FALSE(Stored(done));
  ASSERT_TRUE(builder.Start().ok());
  builder.Add(waiting);  // not successful: nothing happens
  for (int i = 0; i < 400 && !Stored(done); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  builder.Stop();
  std::optional<std::string> text = Stored(done);
  ASSERT_TRUE(text);
  EXPECT_EQ(Json::parse(*text)["claims"].size(), 14u);
  EXPECT_FALSE(Stored(waiting));
  // A purge deletes the claims with the records; a late Build stores nothing.
  ASSERT_TRUE(
      writer_->Run([&](store::StudyStore& st) { return st.PurgeRecords(done); })
          .ok());
  EXPECT_FALSE(Stored(done));
  EXPECT_TRUE(builder.Build(done).ok());
  EXPECT_FALSE(Stored(done));
}

}  // namespace
}  // namespace platoonlab::jobs
