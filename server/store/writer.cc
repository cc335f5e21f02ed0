#include "store/writer.h"

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "store/migrations.h"

namespace platoonlab::store {
namespace {

constexpr size_t kMaxBatch = 256;
// The pause before a batch that met a storage fault is tried again: doubling
// from the first to the longest.
constexpr auto kFirstPause = std::chrono::milliseconds(50);
constexpr auto kMaxPause = std::chrono::milliseconds(2000);
// While it writes, the writer checkpoints this often (PASSIVE: it copies what
// no reader needs and never waits); after this long without writes it
// truncates the WAL (if no reader holds it).
constexpr auto kCheckpointEvery = std::chrono::seconds(1);
constexpr auto kIdleTruncateAfter = std::chrono::seconds(1);
// Durable ops (chunks' commits and attempts) wait this long, or until this
// many are queued, before their transaction starts: with a chunk every
// ~0.7 ms per worker, a transaction each cost a sync and the hot pages
// (the study's row, the records' last leaf) written again each time
// (bench/server_bench.sh: 74-79 k iterations/s unpolled without the wait
// and the larger look-ahead of jobs/study_service.cc, 92 k with both,
// against 96 k for run --db).
constexpr auto kGroupCommitWait = std::chrono::milliseconds(3);
constexpr size_t kGroupCommitOps = 64;

// A checkpoint that does not wait for readers (no busy handler meanwhile).
void Checkpoint(Connection& db, int mode) {
  sqlite3_busy_timeout(db.raw(), 0);
  (void)sqlite3_wal_checkpoint_v2(db.raw(), nullptr, mode, nullptr, nullptr);
  sqlite3_busy_timeout(db.raw(), kBusyTimeoutMs);
}

}  // namespace

Status Writer::Open(const std::string& path, std::unique_ptr<Writer>* out) {
  Connection db;
  Status s = Connection::Open(path, /*create=*/true, &db);
  if (!s.ok()) return s;
  s = Migrate(db);
  if (!s.ok()) return s;
  std::unique_ptr<Writer> w(new Writer(std::move(db)));
  w->thread_ = std::thread([p = w.get()] { p->Loop(); });
  *out = std::move(w);
  return Status::Ok();
}

Writer::~Writer() { Stop(); }

void Writer::Submit(Op op, Done done) {
  Enqueue({std::move(op), std::move(done), false});
}

void Writer::SubmitDurable(Op op, Done done) {
  Enqueue({std::move(op), std::move(done), true});
}

void Writer::Enqueue(Item item) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!stopping_) {
      if (!item.durable) ++urgent_;
      queue_.push_back(std::move(item));
      cv_.notify_one();
      return;
    }
  }
  if (item.done)
    item.done(Status::Cancelled("db", "the server is shutting down"));
}

Status Writer::Run(Op op) {
  std::mutex m;
  std::condition_variable cv;
  bool finished = false;
  Status result;
  Submit(std::move(op), [&](const Status& s) {
    std::lock_guard<std::mutex> lock(m);
    result = s;
    finished = true;
    cv.notify_one();
  });
  std::unique_lock<std::mutex> lock(m);
  cv.wait(lock, [&] { return finished; });
  return result;
}

void Writer::StopRetrying() {
  std::lock_guard<std::mutex> lock(mu_);
  no_retry_ = true;
  cv_.notify_one();
}

void Writer::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    no_retry_ = true;
    cv_.notify_one();
  }
  if (thread_.joinable()) thread_.join();
}

Writer::Health Writer::health() {
  std::lock_guard<std::mutex> lock(mu_);
  return health_;
}

namespace {

bool IsStorageFault(const Status& s) {
  return s.code() == Status::Code::kBusy || s.code() == Status::Code::kIoError;
}

}  // namespace

void Writer::Loop() {
  pthread_setname_np(pthread_self(), "pl-writer");
  Connection& db = store_.connection();
  std::vector<Item> held;  // durable ops of a batch that met a fault
  auto pause = kFirstPause;
  auto last_checkpoint = std::chrono::steady_clock::now();
  bool wal_dirty = false;  // written since the last truncation
  for (;;) {
    std::vector<Item> batch = std::move(held);
    held.clear();
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (!batch.empty()) {
        // Waiting for the fault to pass; new ops join the next attempt.
        cv_.wait_for(lock, pause, [&] { return no_retry_; });
        pause = std::min(pause * 2, kMaxPause);
      } else {
        auto ready = [&] { return stopping_ || !queue_.empty(); };
        if (wal_dirty && !cv_.wait_for(lock, kIdleTruncateAfter, ready)) {
          lock.unlock();
          Checkpoint(db, SQLITE_CHECKPOINT_TRUNCATE);
          wal_dirty = false;
          continue;
        }
        cv_.wait(lock, ready);
        if (queue_.empty()) return;  // stopping, nothing left
        // Group commit: background work waits a moment for company (one
        // transaction, one sync for all of it); a client's write does not.
        cv_.wait_for(lock, kGroupCommitWait, [&] {
          return stopping_ || no_retry_ || urgent_ > 0 ||
                 queue_.size() >= kGroupCommitOps;
        });
      }
      while (!queue_.empty() && batch.size() < kMaxBatch) {
        if (!queue_.front().durable) --urgent_;
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
      // A last try during a shutdown does not wait out a lock held elsewhere.
      sqlite3_busy_timeout(db.raw(), no_retry_ ? 0 : kBusyTimeoutMs);
    }
    std::vector<Status> results(batch.size());
    ClearLastStorageFault();
    Status s;
    {
      Transaction tx(db);
      s = tx.Begin();
      if (s.ok()) {
        for (size_t i = 0; i < batch.size(); ++i) {
          s = db.Exec("SAVEPOINT op");
          if (!s.ok()) break;
          results[i] = batch[i].op(store_);
          // A fault of the storage is the batch's, not the op's: all of it
          // is rolled back and tried again.
          if (IsStorageFault(results[i])) {
            s = results[i];
            break;
          }
          if (!results[i].ok()) (void)db.Exec("ROLLBACK TO op");
          s = db.Exec("RELEASE op");
          if (!s.ok()) break;
        }
        if (s.ok()) s = tx.Commit();
      }
    }  // rolled back unless committed
    // SQLite may have ended the transaction itself (FULL, IOERR) or not.
    if (!s.ok() && sqlite3_get_autocommit(db.raw()) == 0)
      (void)db.Exec("ROLLBACK");
    batches_.fetch_add(1);
    if (!s.ok()) {
      StorageFault fault = LastStorageFault();
      if (fault == StorageFault::kNone && IsStorageFault(s)) {
        fault = s.code() == Status::Code::kBusy ? StorageFault::kLocked
                                                : StorageFault::kIoError;
      }
      std::vector<Item> failed;
      {
        std::lock_guard<std::mutex> lock(mu_);
        const bool retry = fault != StorageFault::kNone && !no_retry_;
        if (fault != StorageFault::kNone) {
          ++(fault == StorageFault::kLocked     ? health_.faults_locked
             : fault == StorageFault::kDiskFull ? health_.faults_disk_full
                                                : health_.faults_io);
        }
        for (Item& item : batch) {
          (retry && item.durable ? held : failed).push_back(std::move(item));
        }
        health_.waiting_ops = held.size();
        health_.fault = held.empty() ? StorageFault::kNone : fault;
        degraded_ = !held.empty();
      }
      for (Item& item : failed) {
        if (item.done) item.done(s);  // nothing of it is stored
      }
      continue;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      health_.fault = StorageFault::kNone;
      health_.waiting_ops = 0;
      degraded_ = false;
    }
    pause = kFirstPause;
    wal_dirty = true;
    if (std::chrono::steady_clock::now() - last_checkpoint > kCheckpointEvery) {
      Checkpoint(db, SQLITE_CHECKPOINT_PASSIVE);
      last_checkpoint = std::chrono::steady_clock::now();
    }
    ops_.fetch_add(batch.size());
    for (size_t i = 0; i < batch.size(); ++i) {
      if (batch[i].done) batch[i].done(results[i]);
    }
  }
}

Status ReadPool::With(const std::function<Status(StudyStore&)>& fn) {
  std::unique_ptr<StudyStore> store;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!free_.empty()) {
      store = std::move(free_.back());
      free_.pop_back();
    }
  }
  if (!store) {
    Connection db;
    Status s = Connection::Open(path_, /*create=*/false, &db);
    if (!s.ok()) return s;
    s = db.Exec("PRAGMA query_only = ON");
    if (!s.ok()) return s;
    store = std::make_unique<StudyStore>(std::move(db));
  }
  Status s = store->connection().Exec("BEGIN");
  if (s.ok()) {
    s = fn(*store);
    Status end = store->connection().Exec(s.ok() ? "COMMIT" : "ROLLBACK");
    if (s.ok()) s = end;
  }
  std::lock_guard<std::mutex> lock(mu_);
  free_.push_back(std::move(store));
  return s;
}

}  // namespace platoonlab::store
