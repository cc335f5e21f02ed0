// The executor seam: the local executor hands back every chunk it is given,
// with the records RunChunk computes for the same iterations, and reports
// the chunks it gives up on (cancelled study, abandoned at shutdown).
#include "jobs/local_executor.h"

#include <gtest/gtest.h>

#include <condition_variable>
#include <map>
#include <mutex>

#include "jobs/local_runner.h"

namespace platoonlab::jobs {
namespace {

struct Outcomes {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<ChunkResult> done;
  std::vector<Chunk> gone;
  size_t total() { return done.size() + gone.size(); }
  void WaitFor(size_t n) {
    std::unique_lock<std::mutex> lock(mu);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(60),
                            [&] { return total() >= n; }));
  }
};

std::shared_ptr<const study::StudyPlan> Plan(int64_t id) {
  auto p = std::make_shared<study::StudyPlan>();
  p->id = id;
  p->owner = std::string(1, 'o');  // (GCC 12 -Wrestrict misfires on = "o")
  p->seed = 42;
  p->iterations = 64;
  p->algorithms = {simcore::Algorithm::kSD, simcore::Algorithm::kDB};
  p->mprs = {0.0, 0.5};
  return p;
}

Chunk ChunkOf(std::shared_ptr<const study::StudyPlan> plan, int point,
              int64_t first, int64_t count) {
  Chunk c;
  c.plan = plan;
  c.point_index = point;
  c.algorithm = plan->algorithm_of(point);
  c.mpr_index = plan->mpr_index_of(point);
  c.mpr = plan->mprs[c.mpr_index];
  c.first = first;
  c.count = count;
  return c;
}

ChunkExecutor::Done Collect(Outcomes* out) {
  return [out](ChunkResult r, const Status& s) {
    std::lock_guard<std::mutex> lock(out->mu);
    if (s.ok()) {
      out->done.push_back(std::move(r));
    } else {
      EXPECT_EQ(s.code(), Status::Code::kCancelled);
      EXPECT_TRUE(r.records.empty());
      out->gone.push_back(std::move(r.chunk));
    }
    out->cv.notify_all();
  };
}

TEST(LocalExecutorTest, EveryChunkComesBackWithTheRecordsOfRunChunk) {
  Outcomes out;
  LocalExecutor ex(3);
  EXPECT_EQ(ex.parallelism(), 3);
  ASSERT_TRUE(ex.Start(Collect(&out)).ok());
  EXPECT_EQ(ex.FreeSlots(), 3);
  auto plan = Plan(1);
  int given = 0;
  for (int point = 0; point < plan->points(); ++point) {
    for (int64_t first = 0; first < 64; first += 16) {
      ex.Execute(ChunkOf(plan, point, first, 16));
      ++given;
    }
  }
  out.WaitFor(given);
  ex.Stop();
  ASSERT_EQ(out.done.size(), static_cast<size_t>(given));
  EXPECT_TRUE(out.gone.empty());
  for (const ChunkResult& r : out.done) {
    std::vector<simcore::IterationRecord> expected;
    RunChunk(plan->params, r.chunk.algorithm, r.chunk.mpr, plan->seed,
             r.chunk.first, r.chunk.count, &expected);
    ASSERT_EQ(r.records.size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(r.records[i].iteration, expected[i].iteration);
      EXPECT_EQ(r.records[i].stream_seed, expected[i].stream_seed);
      EXPECT_EQ(r.records[i].crashes, expected[i].crashes);
      EXPECT_EQ(r.records[i].energy_loss_j, expected[i].energy_loss_j);
      EXPECT_EQ(r.records[i].min_gap_m, expected[i].min_gap_m);
      EXPECT_EQ(r.records[i].steps, expected[i].steps);
    }
  }
}

TEST(LocalExecutorTest, AbandonReportsEveryChunkNotFinished) {
  Outcomes out;
  LocalExecutor ex(1);
  ASSERT_TRUE(ex.Start(Collect(&out)).ok());
  auto plan = Plan(2);
  // Far more work than runs before Abandon(): one long chunk running, the
  // rest queued.
  for (int i = 0; i < 8; ++i) ex.Execute(ChunkOf(plan, 0, i * 1000, 1000));
  EXPECT_EQ(ex.FreeSlots(), 0);
  ex.Abandon();
  EXPECT_EQ(ex.FreeSlots(), 0);
  ex.Execute(ChunkOf(plan, 1, 0, 8));  // after Abandon: reported, not run
  out.WaitFor(9);
  ex.Stop();
  EXPECT_EQ(out.total(), 9u);
  EXPECT_GE(out.gone.size(), 8u);
}

TEST(LocalExecutorTest, CancelDropsTheStudysQueuedChunksOnly) {
  Outcomes out;
  LocalExecutor ex(1);
  ASSERT_TRUE(ex.Start(Collect(&out)).ok());
  auto a = Plan(3), b = Plan(4);
  ex.Execute(ChunkOf(a, 0, 0, 64));
  for (int i = 0; i < 4; ++i) ex.Execute(ChunkOf(a, 1, i * 16, 16));
  ex.Execute(ChunkOf(b, 0, 0, 16));
  ex.Cancel(3);
  out.WaitFor(6);
  ex.Stop();
  for (const Chunk& c : out.gone) EXPECT_EQ(c.plan->id, 3);
  bool b_done = false;
  for (const ChunkResult& r : out.done)
    b_done = b_done || r.chunk.plan->id == 4;
  EXPECT_TRUE(b_done);
  EXPECT_GE(out.gone.size(), 4u);  // at most the first chunk of `a` ran
}

}  // namespace
}  // namespace platoonlab::jobs
