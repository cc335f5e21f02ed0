// The study service: durable submission, cancellation and resumption of
// studies; the fair scheduler choosing the next chunk; the hand-off of chunks
// to an executor (the local worker pool, or another); and the commit of each
// finished chunk through the one writer (records + ledger row + progress in
// one transaction).
#ifndef PLATOONLAB_JOBS_STUDY_SERVICE_H_
#define PLATOONLAB_JOBS_STUDY_SERVICE_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "jobs/chunk_executor.h"
#include "jobs/fair_scheduler.h"
#include "store/study_store.h"
#include "store/writer.h"
#include "study/study_plan.h"
#include "study/study_spec.h"

namespace platoonlab::jobs {

using simcore::Status;

struct ServiceOptions {
  int64_t max_study_iterations = 1'000'000;  // [-] over all points of one study
  int64_t max_active_studies = 4;  // [-] accepted or running, per owner
  // What one owner keeps (studies not purged, their stored bytes), unless an
  // admin set an override for that owner (store::OwnerQuota).
  int64_t max_stored_studies_per_owner = 10'000;           // [-]
  int64_t max_stored_bytes_per_owner = int64_t{10} << 30;  // [bytes] 10 GiB
  // [days] dismissed and failed studies finished longer ago are purged
  // (jobs/retention_sweep.h); 0: kept until purged by hand.
  double retention_days = 0;
};

// An owner's stored-data quota in force and what the owner keeps.
struct StoredQuota {
  int64_t max_studies = 0;
  int64_t max_bytes = 0;
  store::StoredUse use;
};

enum class SubmitResult {
  kCreated,
  kReplayed,              // Idempotency-Key seen before with the same request
  kKeyConflict,           // Idempotency-Key seen before with another request
  kTooManyIterations,     // quota
  kTooManyActive,         // quota
  kTooManyStoredStudies,  // quota: max_stored_studies_per_owner
  kTooManyStoredBytes,    // quota: max_stored_bytes_per_owner
};

enum class CancelResult { kDismissed, kAlreadyDismissed, kFinished, kNotFound };

// One line per event on stderr (or wherever the server sends them).
using EventLog = std::function<void(const std::string&)>;

class StudyService {
 public:
  // `executor` runs the chunks; it is started by Start() and stopped by
  // Shutdown().
  StudyService(store::Writer* writer, store::ReadPool* reads,
               ChunkExecutor* executor, ServiceOptions options, EventLog log);
  ~StudyService();
  StudyService(const StudyService&) = delete;
  StudyService& operator=(const StudyService&) = delete;

  // Queues every unfinished study found in the database and starts the
  // executor. When `stop_requested` (may be empty) turns true, it returns
  // early without starting the executor (a signal during start-up).
  Status Start(const std::function<bool()>& stop_requested = nullptr);
  // Stops handing out chunks; lets running chunks finish for `grace`, then
  // abandons them (not committed: a restart runs them again). Idempotent.
  void Shutdown(std::chrono::milliseconds grace);

  // Stores the study (the answer comes after the commit) and queues it.
  // `quota` (optional) gets the owner's stored-data quota and use as the
  // admission saw them.
  Status Submit(const study::StudySpec& spec, const std::string& owner,
                const std::string& idempotency_key, SubmitResult* result,
                int64_t* id, StoredQuota* quota = nullptr);
  // The stored-data quota in force for `owner` and what it keeps.
  Status StoredQuotaOf(const std::string& owner, StoredQuota* out);
  Status Cancel(int64_t id, bool purge, CancelResult* result);

  const ServiceOptions& options() const { return options_; }
  ChunkExecutor* executor() const { return executor_; }
  // The writer's view of the storage (/healthz: degraded while a fault holds
  // commits back).
  store::Writer::Health storage_health() { return writer_->health(); }
  // Called (on the writer's thread, once per study) when a study's last chunk
  // made it successful. Set before Start().
  void OnSuccessful(std::function<void(int64_t)> fn) {
    on_successful_ = std::move(fn);
  }
  // Called (on the writer's thread) with each chunk just committed, its
  // records as stored: lets a summary extend its aggregates without reading
  // them back. Set before Start().
  void OnChunkCommitted(
      std::function<void(std::shared_ptr<const store::ChunkWrite>)> fn) {
    on_chunk_committed_ = std::move(fn);
  }

  // For /metrics.
  struct Stats {
    int64_t pending_chunks = 0;
    int64_t chunks_in_flight = 0;
    int64_t iterations_committed = 0;  // since start
    double iterations_per_second = 0;  // over the last 10 s
    int workers = 0;                   // the executor's parallelism
    uint64_t writer_batches = 0;
    uint64_t writer_ops = 0;
    store::Writer::Health storage;
  };
  Stats stats();

 private:
  // Marks the study failed through the writer; logs it once that is stored.
  void MarkFailedAndLog(int64_t id, const std::string& error);
  Status ReadStoredQuota(store::StudyStore& st, const std::string& owner,
                         StoredQuota* out) const;
  void Queue(std::shared_ptr<const study::StudyPlan> plan,
             const std::vector<store::LedgerEntry>& done);
  // Hands chunks to the executor while it has free slots and the writer keeps
  // up (none while a storage fault holds commits back: memory stays bounded).
  // Each chunk's attempt is committed first (store::StudyStore::StartAttempt),
  // so that a process dying in the middle of it is counted. Called with mu_
  // held.
  void DispatchLocked();
  // Commits the chunk's attempt, then hands it to the executor.
  void StartChunkLocked(Chunk chunk);
  void OnAttemptStarted(Chunk chunk, const Status& s,
                        const store::AttemptOutcome& outcome);
  // One chunk less in flight (committed, dropped or abandoned).
  void EndInFlightLocked(const Chunk& chunk);
  // The chunk will not be committed: its attempt is given back, its slot freed.
  void DropLocked(const Chunk& chunk, bool release_attempt);
  // The executor's outcome of a chunk.
  void OnChunkDone(ChunkResult result, const Status& status);
  void OnCommitted(const Chunk& chunk, const Status& s,
                   const store::ChunkOutcome& outcome,
                   std::shared_ptr<const store::ChunkWrite> write);

  store::Writer* writer_;
  store::ReadPool* reads_;
  ChunkExecutor* executor_;
  const ServiceOptions options_;
  // Chunks run or awaiting their commit, per worker; the look-ahead's bounds
  // beyond that (DispatchLocked): chunks per worker, their predicted work [s]
  // and their predicted memory [bytes] per worker (study::ChunkPeakBytes).
  static constexpr int kInFlightPerWorker = 4;
  static constexpr int kAheadPerWorker = 32;
  static constexpr double kLookAheadSeconds = 0.2;
  static constexpr double kLookAheadBytes = 16.0 * (1 << 20);
  const int64_t max_in_flight_;  // chunks run or awaiting their commit
  EventLog log_;
  std::function<void(int64_t)> on_successful_;
  std::function<void(std::shared_ptr<const store::ChunkWrite>)>
      on_chunk_committed_;

  std::mutex mu_;
  std::condition_variable idle_cv_;  // a chunk was committed or abandoned
  FairScheduler scheduler_;          // guarded by mu_
  std::map<int64_t, int>
      in_flight_;  // study -> chunks being run or committed; mu_
  std::map<int64_t, bool> started_;  // studies already marked running; mu_
  int64_t chunks_in_flight_ = 0;     // mu_
  int starting_ = 0;          // chunks whose attempt is being committed; mu_
  double in_flight_s_ = 0.0;  // [s] predicted work of the chunks in flight; mu_
  double in_flight_bytes_ = 0.0;  // [bytes] and their predicted memory; mu_
  std::set<int64_t> dismissed_;  // cancelled studies with chunks in flight; mu_
  // Chunks that were running when the process last died (attempts not
  // ended): each runs alone, before anything else, so that a crash is
  // counted against the chunk that caused it and no other. mu_
  std::deque<store::ChunkKey> suspects_;
  bool isolating_ = false;  // suspects left or one in flight; mu_
  bool stopping_ = false;   // mu_
  std::deque<std::pair<std::chrono::steady_clock::time_point, int64_t>>
      recent_;                     // mu_
  int64_t committed_ = 0;          // mu_
  bool started_executor_ = false;  // mu_
};

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_STUDY_SERVICE_H_
