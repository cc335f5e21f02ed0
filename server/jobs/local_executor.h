// The local executor: a pool of worker threads in this process, each running
// one chunk at a time through simcore at a lower CPU priority (nice), so that
// requests stay responsive with every core busy.
#ifndef PLATOONLAB_JOBS_LOCAL_EXECUTOR_H_
#define PLATOONLAB_JOBS_LOCAL_EXECUTOR_H_

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "jobs/chunk_executor.h"

namespace platoonlab::jobs {

class LocalExecutor : public ChunkExecutor {
 public:
  explicit LocalExecutor(int workers);
  ~LocalExecutor() override;

  const char* name() const override { return "local"; }
  int parallelism() const override { return workers_; }
  bool computing_here() const override { return running_.load() > 0; }
  Status Start(Done done) override;
  int FreeSlots() override;
  void Execute(Chunk chunk) override;
  void Cancel(int64_t study_id) override;
  void Abandon() override;
  void Stop() override;

 private:
  // What one worker runs: the study of its chunk and the flag that stops it
  // at the next step (simcore polls it).
  struct Slot {
    int64_t study = 0;  // mu_; 0 when idle
    std::atomic<bool> stop{false};
  };
  void WorkerLoop(Slot* slot);

  const int workers_;
  Done done_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Chunk> queue_;      // mu_
  std::atomic<int> running_{0};  // changed under mu_
  bool stopping_ = false;        // mu_
  std::atomic<bool> abandon_{false};
  std::vector<std::unique_ptr<Slot>> slots_;  // one per worker, made by Start
  std::vector<std::thread> threads_;
};

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_LOCAL_EXECUTOR_H_
