// Determinism (docs/model.md section 8): the same study gives bit-identical
// records and summaries whatever the thread count and the chunk size.
#include "jobs/local_runner.h"

#include <gtest/gtest.h>

#include <cstring>

#include "api/summary_json.h"

namespace platoonlab::jobs {
namespace {

// FNV-1a over every field of every record, in the order the sink sees them.
class RecordHash {
 public:
  void Bytes(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 1099511628211ULL;
  }
  template <typename T>
  void Value(const T& v) {
    Bytes(&v, sizeof v);
  }
  void Add(simcore::Algorithm a, int mpr_index,
           const simcore::IterationRecord& r) {
    Value(a);
    Value(mpr_index);
    Value(r.iteration);
    Value(r.stream_seed);
    Bytes(r.layout.data(), r.layout.size());
    Value(r.crashes);
    Value(r.energy_loss_j);
    Value(r.min_gap_m);
    Value(r.min_ttc_s);
    Value(r.steps);
    Value(r.contacts);
    Value(r.solver_solves);
    Value(r.solver_fallbacks);
    Value(r.solver_evaluations);
    for (const auto& c : r.crash_records) {
      Value(c.car);
      Value(c.time_s);
      Value(c.impact_speed_mps);
      Value(c.energy_loss_j);
      Value(c.striker_type);
      Value(c.struck_type);
    }
  }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 1469598103934665603ULL;
};

struct Outcome {
  uint64_t hash;
  std::string summary;
  int64_t records;
};

Outcome RunStudy(int threads, int chunk, int window = 4096) {
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD, simcore::Algorithm::kDB,
                     simcore::Algorithm::kSMC};
  spec.mprs = {0.0, 0.3, 0.7, 1.0};
  spec.iterations = 150;
  spec.seed = 99;
  RecordHash hash;
  int64_t count = 0;
  LocalRunOptions opt;
  opt.threads = threads;
  opt.chunk_size = chunk;
  opt.window = window;
  int64_t expected_next = 0;
  opt.sink = [&](const LocalPoint& point,
                 std::span<const simcore::IterationRecord> recs) {
    EXPECT_EQ(point.point_index,
              static_cast<int>(expected_next / spec.iterations));
    for (const auto& r : recs) {
      EXPECT_EQ(static_cast<int64_t>(r.iteration),
                expected_next % spec.iterations);
      ++expected_next;
      hash.Add(point.algorithm, point.mpr_index, r);
      ++count;
    }
    return simcore::Status::Ok();
  };
  std::vector<simcore::SummaryPoint> points;
  EXPECT_TRUE(RunStudyLocally(spec, opt, &points).ok());
  return {hash.value(), api::SummaryText(spec.seed, spec.params, points, false),
          count};
}

TEST(DeterminismTest, SameRecordsForAnyThreadCountAndChunkSize) {
  const Outcome base = RunStudy(1, 64);
  EXPECT_EQ(base.records, 3 * 4 * 150);
  struct Split {
    int threads, chunk, window;
  };
  for (auto [threads, chunk, window] : {Split{2, 64, 4096},
                                        {7, 64, 100},
                                        {2, 1, 37},
                                        {7, 13, 4096},
                                        {1, 1000, 1}}) {
    const Outcome o = RunStudy(threads, chunk, window);
    EXPECT_EQ(o.hash, base.hash) << threads << " threads, chunk " << chunk;
    EXPECT_EQ(o.summary, base.summary)
        << threads << " threads, chunk " << chunk;
  }
}

TEST(DeterminismTest, ASeedChangesTheRecords) {
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD};
  spec.mprs = {0.5};
  spec.iterations = 50;
  std::vector<simcore::SummaryPoint> a, b;
  ASSERT_TRUE(RunStudyLocally(spec, {}, &a).ok());
  spec.seed = 7;
  ASSERT_TRUE(RunStudyLocally(spec, {}, &b).ok());
  EXPECT_NE(api::SummaryText(42, spec.params, a, false),
            api::SummaryText(42, spec.params, b, false));
}

}  // namespace
}  // namespace platoonlab::jobs
