#include "jobs/local_executor.h"

#include <pthread.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <memory>

#include "simcore/simulation.h"

namespace platoonlab::jobs {
namespace {

constexpr int kWorkerNice = 10;

Status Gone() {
  return Status::Cancelled("chunk",
                           "abandoned (the study was cancelled or "
                           "the server is stopping)");
}

}  // namespace

LocalExecutor::LocalExecutor(int workers) : workers_(std::max(1, workers)) {}

LocalExecutor::~LocalExecutor() {
  Abandon();
  Stop();
}

Status LocalExecutor::Start(Done done) {
  done_ = std::move(done);
  for (int i = 0; i < workers_; ++i) slots_.push_back(std::make_unique<Slot>());
  for (int i = 0; i < workers_; ++i)
    threads_.emplace_back([this, slot = slots_[i].get()] { WorkerLoop(slot); });
  return Status::Ok();
}

int LocalExecutor::FreeSlots() {
  std::lock_guard<std::mutex> lock(mu_);
  if (stopping_ || abandon_) return 0;
  return std::max(0, workers_ - running_ - static_cast<int>(queue_.size()));
}

void LocalExecutor::Execute(Chunk chunk) {
  // Taken even after Abandon(): a worker then reports it abandoned from its
  // own thread (the caller may hold its own lock).
  std::lock_guard<std::mutex> lock(mu_);
  queue_.push_back(std::move(chunk));
  cv_.notify_one();
}

void LocalExecutor::Cancel(int64_t study_id) {
  std::vector<Chunk> dropped;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = queue_.begin(); it != queue_.end();) {
      if (it->plan->id == study_id) {
        dropped.push_back(std::move(*it));
        it = queue_.erase(it);
      } else {
        ++it;
      }
    }
    // Running chunks of the study stop at their next step.
    for (auto& slot : slots_) {
      if (slot->study == study_id) slot->stop = true;
    }
  }
  for (Chunk& c : dropped) done_(ChunkResult{std::move(c), {}}, Gone());
}

void LocalExecutor::Abandon() {
  std::deque<Chunk> dropped;
  {
    std::lock_guard<std::mutex> lock(mu_);
    abandon_ = true;
    for (auto& slot : slots_) slot->stop = true;
    dropped.swap(queue_);
    cv_.notify_all();
  }
  for (Chunk& c : dropped) done_(ChunkResult{std::move(c), {}}, Gone());
}

void LocalExecutor::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    cv_.notify_all();
  }
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void LocalExecutor::WorkerLoop(Slot* slot) {
  pthread_setname_np(pthread_self(), "pl-worker");
  // Simulation yields the CPU to the request threads: the API stays responsive
  // with every core busy (Linux: a thread's own nice value).
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)),
                    kWorkerNice);
  std::shared_ptr<const study::StudyPlan> sim_plan;
  int64_t sim_sweep_index = 0;  // the sweep point of sim_plan simulated
  std::unique_ptr<simcore::Simulator> sim;
  for (;;) {
    Chunk chunk;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
      chunk = std::move(queue_.front());
      queue_.pop_front();
      ++running_;
      slot->study = chunk.plan->id;
      slot->stop = abandon_.load();
    }
    const int64_t sweep_index = chunk.plan->sweep_index_of(chunk.mpr_index);
    if (sim_plan != chunk.plan || sim_sweep_index != sweep_index) {
      sim = std::make_unique<simcore::Simulator>(
          chunk.plan->params_at(chunk.mpr_index));
      sim->set_cancel_flag(&slot->stop);
      sim_plan = chunk.plan;
      sim_sweep_index = sweep_index;
    }
    std::vector<simcore::IterationRecord> records(
        static_cast<size_t>(chunk.count));
    bool abandoned = slot->stop.load(std::memory_order_relaxed);
    if (!abandoned) {
      // The batched engine where the catalogue has one (the stop is polled
      // per step either way).
      sim->RunBatch(chunk.algorithm, chunk.mpr,
                    static_cast<uint64_t>(chunk.plan->seed),
                    static_cast<uint64_t>(chunk.first),
                    static_cast<uint64_t>(chunk.count), records.data());
      abandoned = sim->cancelled();  // stopped mid-iteration: partial records
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      --running_;
      slot->study = 0;
      slot->stop = abandon_.load();
    }
    if (abandoned) {
      done_(ChunkResult{std::move(chunk), {}}, Gone());
    } else {
      done_(ChunkResult{std::move(chunk), std::move(records)}, Status::Ok());
    }
  }
}

}  // namespace platoonlab::jobs
