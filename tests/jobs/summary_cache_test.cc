// The incremental summary (api/summary_cache.cc) over a real SQLite file: a
// sweep study's chunks are committed in a shuffled order, each handed to the
// cache as the service does (Committed); after every few commits the cache's
// partial summary equals a cold rebuild's (a new cache reading every stored
// record) byte for byte, in summary/1 and summary/2, and so does the final
// one. Chunks that come early wait in the store until their gap is filled.
#include "api/summary_cache.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "jobs/chunk.h"
#include "jobs/local_runner.h"
#include "study/clock.h"
#include "study/study_plan.h"
#include "study/sweep.h"

namespace platoonlab::jobs {
namespace {

class SummaryCacheIncrementalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/platoonlab-summary-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    ASSERT_TRUE(store::Writer::Open(dir_ + "/t.sqlite", &writer_).ok());
    reads_ = std::make_unique<store::ReadPool>(dir_ + "/t.sqlite");
  }
  void TearDown() override {
    writer_->Stop();
    std::filesystem::remove_all(dir_);
  }

  study::StudyRow Row(int64_t id) {
    std::optional<study::StudyRow> row;
    EXPECT_TRUE(
        reads_
            ->With([&](store::StudyStore& st) { return st.GetStudy(id, &row); })
            .ok());
    return row.value_or(study::StudyRow{});
  }

  // The cache's document for the study as stored now, once it has caught up
  // (a running study's is rebuilt in the background).
  std::string Caught(api::SummaryCache& cache, int64_t id, int schema) {
    const study::StudyRow row = Row(id);
    std::shared_ptr<const api::SummaryDoc> doc;
    for (int i = 0; i < 5000; ++i) {
      EXPECT_TRUE(cache.Get(row, &doc, schema).ok());
      if (doc && doc->iterations_done == row.iterations_done &&
          doc->status == row.status)
        return doc->body;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << "the summary did not catch up";
    return "";
  }

  std::string Cold(int64_t id, int schema) {
    api::SummaryCache cold(reads_.get());
    std::shared_ptr<const api::SummaryDoc> doc;
    EXPECT_TRUE(cold.Get(Row(id), &doc, schema).ok());
    return doc ? doc->body : "";
  }

  std::string dir_;
  std::unique_ptr<store::Writer> writer_;
  std::unique_ptr<store::ReadPool> reads_;
};

TEST_F(SummaryCacheIncrementalTest, AnyCommitOrderEqualsTheColdRebuild) {
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD, simcore::Algorithm::kDB};
  spec.mprs = {0.0, 0.5};
  spec.iterations = 200;  // 3 chunks of 64 and one of 8 per point
  spec.seed = 11;
  study::SweepAxis axis;
  ASSERT_TRUE(study::SweepRange("hv.reaction_time_s.mean", 0.8, 1.4, 0.6,
                                "sweep", &axis)
                  .ok());
  spec.sweep = {axis};
  study::StudyRow row = study::NewStudyRow(spec, "t", study::NowUtc());
  int64_t id = 0;
  ASSERT_TRUE(
      writer_
          ->Run([&](store::StudyStore& st) { return st.InsertStudy(row, &id); })
          .ok());
  row.id = id;
  study::StudyPlan plan;
  ASSERT_TRUE(study::PlanFromRow(row, &plan).ok());
  ASSERT_EQ(plan.grid_points(), 4);  // 2 MPRs x 2 sweep values

  std::vector<std::shared_ptr<store::ChunkWrite>> chunks;
  for (int p = 0; p < plan.points(); ++p) {
    const simcore::Algorithm alg = plan.algorithm_of(p);
    const int m = plan.mpr_index_of(p);
    for (int64_t first = 0; first < plan.iterations; first += 64) {
      const int64_t count = std::min<int64_t>(64, plan.iterations - first);
      std::vector<simcore::IterationRecord> records;
      RunChunk(plan.params_at(m), alg, plan.mpr_of(m), plan.seed,
               static_cast<uint64_t>(first), static_cast<uint64_t>(count),
               &records);
      chunks.push_back(std::make_shared<store::ChunkWrite>(
          MakeChunkWrite(id, p, alg, m, plan.mpr_of(m), std::move(records))));
    }
  }
  std::mt19937 rng(7);
  std::shuffle(chunks.begin(), chunks.end(), rng);
  // The last chunk of each point before its first: that one waits.
  ASSERT_GT(chunks.size(), 8u);

  api::SummaryCache cache(reads_.get(), api::kSummaryCacheBytes,
                          std::chrono::steady_clock::duration::zero());
  std::string first[2];
  for (int schema = 1; schema <= 2; ++schema)
    first[schema - 1] = Caught(cache, id, schema);  // nothing stored yet
  size_t checks = 0;
  for (size_t c = 0; c < chunks.size(); ++c) {
    store::ChunkOutcome outcome;
    ASSERT_TRUE(writer_
                    ->Run([&](store::StudyStore& st) {
                      return st.CommitChunk(*chunks[c], study::NowUtc(),
                                            &outcome);
                    })
                    .ok());
    ASSERT_TRUE(outcome.written);
    cache.Committed(chunks[c]);
    if (c % 3 == 2 || c + 1 == chunks.size()) {
      for (int schema = 1; schema <= 2; ++schema) {
        const std::string ours = Caught(cache, id, schema);
        ASSERT_EQ(ours, Cold(id, schema))
            << "after " << c + 1 << " commits, summary/" << schema;
        ++checks;
      }
    }
  }
  EXPECT_GT(checks, 10u);
  const study::StudyRow done = Row(id);
  ASSERT_EQ(done.status, study::StudyStatus::kSuccessful);
  for (int schema = 1; schema <= 2; ++schema) {
    const std::string final_doc = Caught(cache, id, schema);
    EXPECT_NE(final_doc, first[schema - 1]);
    EXPECT_EQ(final_doc, Cold(id, schema)) << "summary/" << schema;
    // The sweep's values are in it.
    EXPECT_NE(final_doc.find("hv.reaction_time_s.mean"), std::string::npos);
  }
}

// A running study's first (cold) build reads every stored record and takes
// long; the refreshes after it read only what was committed since, and their
// pace follows that cost, not the cold build's: the next partial summary
// comes at once (partial_refresh 0 here), not 5 cold builds later.
TEST_F(SummaryCacheIncrementalTest, ColdBuildDoesNotSetTheRefreshPace) {
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD};
  spec.mprs = {0.5};
  constexpr int64_t kStored = 80000;  // before the first build
  spec.iterations = kStored + 3 * 64;
  spec.seed = 5;
  study::StudyRow row = study::NewStudyRow(spec, "t", study::NowUtc());
  int64_t id = 0;
  ASSERT_TRUE(
      writer_
          ->Run([&](store::StudyStore& st) { return st.InsertStudy(row, &id); })
          .ok());
  row.id = id;
  study::StudyPlan plan;
  ASSERT_TRUE(study::PlanFromRow(row, &plan).ok());
  // 64 simulated records, repeated under consecutive indices: the cadence
  // needs many stored records, not many simulations.
  std::vector<simcore::IterationRecord> base;
  RunChunk(plan.params_at(0), simcore::Algorithm::kSD, plan.mpr_of(0),
           plan.seed, 0, 64, &base);
  ASSERT_EQ(base.size(), 64u);
  auto chunk_at = [&](int64_t first, int64_t count) {
    std::vector<simcore::IterationRecord> records;
    for (int64_t i = first; i < first + count; ++i) {
      records.push_back(base[static_cast<size_t>(i % 64)]);
      records.back().iteration = static_cast<uint64_t>(i);
    }
    return std::make_shared<store::ChunkWrite>(MakeChunkWrite(
        id, 0, simcore::Algorithm::kSD, 0, plan.mpr_of(0), std::move(records)));
  };
  auto commit = [&](const std::shared_ptr<store::ChunkWrite>& chunk) {
    store::ChunkOutcome outcome;
    ASSERT_TRUE(writer_
                    ->Run([&](store::StudyStore& st) {
                      return st.CommitChunk(*chunk, study::NowUtc(), &outcome);
                    })
                    .ok());
    ASSERT_TRUE(outcome.written);
  };
  for (int64_t first = 0; first < kStored; first += 8000)
    commit(chunk_at(first, 8000));

  api::SummaryCache cache(reads_.get(), api::kSummaryCacheBytes,
                          std::chrono::steady_clock::duration::zero());
  std::shared_ptr<const api::SummaryDoc> doc;
  const auto cold_start = std::chrono::steady_clock::now();
  ASSERT_TRUE(cache.Get(Row(id), &doc, 1).ok());
  const auto cold = std::chrono::steady_clock::now() - cold_start;
  ASSERT_EQ(doc->iterations_done, kStored);
  // Nothing incremental timed yet: the floor, not 5 x the cold build.
  EXPECT_EQ(cache.RefreshDelay(id, 1),
            std::chrono::steady_clock::duration::zero());

  for (int k = 0; k < 2; ++k) {
    const auto chunk = chunk_at(kStored + 64 * k, 64);
    commit(chunk);
    cache.Committed(chunk);
    const study::StudyRow now = Row(id);
    ASSERT_EQ(now.iterations_done, kStored + 64 * (k + 1));
    ASSERT_TRUE(study::IsActive(now.status));
    const auto start = std::chrono::steady_clock::now();
    for (;;) {
      ASSERT_TRUE(cache.Get(now, &doc, 1).ok());
      if (doc->iterations_done == now.iterations_done) break;
      // The old pace (5 x the cold build from its end) cannot be this fast.
      ASSERT_LT(std::chrono::steady_clock::now() - start, 2 * cold)
          << "refresh " << k << " waited for the cold build's pace";
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    // Timed now: 5 x the refresh, which adds 64 records from memory.
    const auto delay = cache.RefreshDelay(id, 1);
    EXPECT_GT(delay, std::chrono::steady_clock::duration::zero());
    EXPECT_LT(delay, 5 * cold) << "refresh " << k;
  }
  // The partial summary is still the cold rebuild's, byte for byte.
  EXPECT_EQ(doc->body, Cold(id, 1));
}

}  // namespace
}  // namespace platoonlab::jobs
