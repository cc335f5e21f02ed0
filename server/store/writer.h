// The one writer connection. Every write of the service is an Op handed to this
// thread; it takes whatever has queued up (a batch) and runs it in one
// BEGIN IMMEDIATE transaction, each op inside its own savepoint so that a
// failing op does not take the others down. `done` callbacks run after the
// commit.
//
// A storage fault outside the process (the database locked elsewhere beyond
// the busy timeout, a full disk, an I/O error) fails no durable op: the batch
// is rolled back and its durable ops are tried again with a growing pause
// (50 ms doubling to 2 s) until the fault passes; ops of requests (Run) get
// the fault as their answer (503). While a batch waits, health() says why.
#ifndef PLATOONLAB_STORE_WRITER_H_
#define PLATOONLAB_STORE_WRITER_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "store/study_store.h"

namespace platoonlab::store {

class Writer {
 public:
  using Op = std::function<Status(StudyStore&)>;
  using Done = std::function<void(const Status&)>;

  // Opens (creating) and migrates `path`, then starts the writer thread.
  static Status Open(const std::string& path, std::unique_ptr<Writer>* out);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Queues `op`; `done` (may be empty) gets its status once the batch
  // committed.
  void Submit(Op op, Done done);
  // The same for work that must not be lost to a passing storage fault (a
  // chunk's commit, its attempt): tried again until it commits, until the op
  // itself fails, or until StopRetrying()/Stop(). The op must give the same
  // result when it runs again (a rolled-back batch left nothing behind).
  // Background work: it may wait a few milliseconds for other durable ops to
  // share its transaction (group commit); a Submit or Run cuts that short.
  void SubmitDurable(Op op, Done done);
  // Queues `op` and waits for its committed status.
  Status Run(Op op);
  // Durable ops waiting for a fault to pass get the fault as their status at
  // their next try, which does not wait for a lock held elsewhere either (a
  // shutdown does not wait for a disk to be freed).
  void StopRetrying();
  // Runs what is queued, then stops the thread. Later Submits fail.
  void Stop();

  uint64_t batches() const { return batches_.load(); }
  uint64_t ops() const { return ops_.load(); }

  // For /healthz and /metrics.
  struct Health {
    StorageFault fault = StorageFault::kNone;  // of the batch now waiting
    size_t waiting_ops = 0;  // durable ops held back by the fault
    uint64_t faults_locked = 0, faults_disk_full = 0, faults_io = 0;  // batches
  };
  Health health();
  // True while a batch waits for a fault to pass (no new work should start).
  bool degraded() const { return degraded_.load(); }

 private:
  explicit Writer(Connection db) : store_(std::move(db)) {}
  void Loop();

  struct Item {
    Op op;
    Done done;
    bool durable = false;
  };
  void Enqueue(Item item);
  StudyStore
      store_;  // touched by the writer thread only (and Open before it starts)
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Item> queue_;  // guarded by mu_
  bool stopping_ = false;   // guarded by mu_
  bool no_retry_ = false;   // guarded by mu_
  size_t urgent_ = 0;       // guarded by mu_: queued ops that are not durable
  Health health_;           // guarded by mu_
  std::atomic<bool> degraded_{false};
  std::thread thread_;
  std::atomic<uint64_t> batches_{0}, ops_{0};
};

// Read connections for handlers, opened on demand and reused.
class ReadPool {
 public:
  explicit ReadPool(std::string path) : path_(std::move(path)) {}
  ReadPool(const ReadPool&) = delete;
  ReadPool& operator=(const ReadPool&) = delete;

  // Runs `fn` on a free read connection inside one read transaction (a
  // consistent snapshot).
  Status With(const std::function<Status(StudyStore&)>& fn);

 private:
  std::string path_;
  std::mutex mu_;
  std::vector<std::unique_ptr<StudyStore>> free_;  // guarded by mu_
};

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_WRITER_H_
