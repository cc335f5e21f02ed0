// Where chunks run. The StudyService decides which chunk runs next (the fair
// scheduler) and commits every result through the one writer and the chunk
// ledger; an executor only runs chunks and hands back their records.
//
// The seam is made for executors whose chunks finish in another process or on
// another machine: results may come back on any thread, in any order, late,
// or twice (the ledger makes a second commit of the same chunk change
// nothing), and a chunk an executor gives up on is reported as abandoned, to
// be run again after a restart. The service hands an executor FreeSlots()
// chunks plus a short look-ahead (two per unit of parallelism: each chunk's
// attempt is committed before it is handed over), so that the fair order is
// decided as late as possible. Before a chunk is handed over the service has
// committed its attempt (store::StudyStore::StartAttempt); an executor that
// runs chunks elsewhere counts its own task attempts the same way.
#ifndef PLATOONLAB_JOBS_CHUNK_EXECUTOR_H_
#define PLATOONLAB_JOBS_CHUNK_EXECUTOR_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "jobs/chunk.h"
#include "simcore/status.h"
#include "simcore/types.h"

namespace platoonlab::jobs {

using simcore::Status;

struct ChunkResult {
  Chunk chunk;
  std::vector<simcore::IterationRecord> records;  // chunk.first, first + 1, ...
};

// One job of a cluster executor, as the study resource shows it.
struct ExecutorJob {
  std::string id;     // the scheduler's job id
  std::string array;  // the array's index range, "0-3%2"
  std::string state;  // "pending", "running", "finished", "failed", ...
};

class ChunkExecutor {
 public:
  // Called once per chunk handed to Execute: with its records, or with an
  // error status when the executor gave up on it (`records` then empty).
  // Never called with an executor lock held.
  using Done = std::function<void(ChunkResult result, const Status& status)>;

  virtual ~ChunkExecutor() = default;

  // "local", ...: for logs and metrics.
  virtual const char* name() const = 0;
  // True when its chunks run inside this process, so that a chunk can take
  // the process down with it: the service then commits each chunk's attempt
  // before handing it over (the crash-loop guard, store/attempts.cc). An
  // executor whose chunks run elsewhere counts its own task attempts.
  virtual bool counts_attempts() const { return true; }
  // Chunks it runs at once (for metrics and the commit backlog bound).
  virtual int parallelism() const = 0;
  // True while chunks are simulated on this machine's cores (the request
  // threads then keep to their share of them: http/cpu_budget.h).
  virtual bool computing_here() const { return false; }

  // Starts the executor; `done` receives every chunk's outcome.
  virtual Status Start(Done done) = 0;
  // How many more chunks it could start now (Execute queues more).
  virtual int FreeSlots() = 0;
  // Queues `chunk` to run; returns at once, without calling `done` (the
  // caller may hold a lock that `done` takes).
  virtual void Execute(Chunk chunk) = 0;
  // Gives up on the study's chunks: those not yet started at once, running
  // ones at their next simulation step (all reported as cancelled), so that a
  // DELETE stops the work within a second.
  virtual void Cancel(int64_t study_id) = 0;
  // Gives up on every chunk, running ones at their next simulation step
  // (reported as cancelled): used when a shutdown's grace period is over.
  virtual void Abandon() = 0;
  // Stops for good once nothing runs; Execute must not be called after it.
  virtual void Stop() = 0;

  // The study's jobs (cluster executors; empty for the local pool).
  virtual std::vector<ExecutorJob> Jobs(int64_t /*study_id*/) { return {}; }
  // The executor's own /metrics lines (Prometheus text).
  virtual std::string MetricsText() { return ""; }
  // Why it cannot make progress now (/healthz's reason, e.g. "spool
  // stalled"); empty when healthy.
  virtual std::string HealthProblem() { return ""; }
};

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_CHUNK_EXECUTOR_H_
