// The Slurm executor: runs a study's chunks as Slurm job arrays
// (`sbatch --array=0-K%M --parsable`), each array task running
// `platoonlab worker` on a contiguous run of chunks and writing result files
// into the shared spool (jobs/spool.h). The server stays the coordinator and
// the only writer of its database: this executor hands each verified result
// back to the StudyService, which commits it through the chunk ledger.
//
// The spool is the source of truth, not Slurm's accounting (a cluster may have
// none): a task has delivered what its result files hold; it has ended when
// its completion marker is there or it is no longer in `squeue`. An ended task
// that left chunks undelivered is resubmitted for those chunks, up to
// max_attempts submissions; then they are reported failed with what is known
// of the task, and the study fails. Job names carry the server's own id and
// the study, so that a restarted server re-adopts its running jobs.
//
// Nothing found in the spool is trusted: every spool call runs on a helper
// thread with a deadline (jobs/spool_io.h; a stalled file system makes
// Health() "spool stalled" and never blocks the poller or a shutdown), reads
// regular files only (jobs/spool_fs.h), and every result's values are checked
// (jobs/spool_check.h). A bad result file is moved aside into
// SPOOL/rejected/, logged, and its chunk runs again; after max_attempts the
// study fails naming the chunk and the reason.
#ifndef PLATOONLAB_JOBS_SLURM_EXECUTOR_H_
#define PLATOONLAB_JOBS_SLURM_EXECUTOR_H_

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
#include <thread>
#include <vector>

#include "jobs/chunk_executor.h"
#include "jobs/slurm_cli.h"
#include "jobs/spool.h"
#include "jobs/spool_io.h"

namespace platoonlab::jobs {

struct SlurmOptions {
  std::string spool;           // absolute; shared with the compute nodes
  std::string server_id;       // store::StudyStore::ServerId
  std::string worker_program;  // platoonlab's path on the compute nodes
  std::string partition;       // empty: the cluster's default
  // "ACCOUNT" for every owner, or "owner=account,...[,*=account]".
  std::string account;
  std::vector<std::string> sbatch_args;  // passed before the script
  int max_running = 8;                   // tasks queued or running at once
  int chunks_per_task = 0;               // 0: from the cost estimate
  int max_attempts = 3;                  // submissions of one chunk
  std::chrono::milliseconds poll{500};
  // Longest wait for one spool call before the spool counts as stalled.
  std::chrono::milliseconds spool_deadline{5000};
  std::string sbatch = "sbatch", squeue = "squeue", scancel = "scancel";
  std::function<void(const std::string&)> log;
};

// Chunks of `plan`'s `algorithm` that make a task of about `target` seconds
// (a local estimate: vehicle-steps per chunk times a per-step cost), at least
// 1 and at most kMaxChunksPerTask.
inline constexpr int kMaxChunksPerTask = 4096;
int DefaultChunksPerTask(const study::StudyPlan& plan,
                         simcore::Algorithm algorithm, double target_seconds);

class SlurmExecutor : public ChunkExecutor {
 public:
  explicit SlurmExecutor(SlurmOptions options);
  ~SlurmExecutor() override;

  const char* name() const override { return "slurm"; }
  // Its chunks run on cluster nodes, not in this process: it counts task
  // attempts itself.
  bool counts_attempts() const override { return false; }
  int parallelism() const override;
  Status Start(Done done) override;
  int FreeSlots() override;
  void Execute(Chunk chunk) override;
  void Cancel(int64_t study_id) override;
  void Abandon() override;
  void Stop() override;
  std::vector<ExecutorJob> Jobs(int64_t study_id) override;
  std::string MetricsText() override;
  std::string HealthProblem() override;

 private:
  struct Entry {  // a chunk handed to Execute, settled exactly once
    Chunk chunk;
    int attempt = 1;
    bool settled = false;
    std::string rejected;  // why its last result file was refused
  };
  using EntryPtr = std::shared_ptr<Entry>;
  struct ChunkKey {
    int64_t study;
    int point;
    int64_t first;
    auto operator<=>(const ChunkKey&) const = default;
  };
  enum class TaskState {
    kPending,  // submitted, or queued in squeue
    kRunning,  // running or completing in squeue
    kEnded,    // its marker is there, or it left the queue; or cancelled
    kFailed,   // ended with chunks undelivered
  };
  struct Task {
    int64_t study = 0;
    std::string batch;  // folder and job-name suffix
    int index = 0;      // array task id
    int attempt = 1;
    std::string job_id;  // the array's job id
    TaskState state = TaskState::kPending;
    std::vector<EntryPtr> entries;  // chunks it was asked for, undelivered
    std::set<ChunkKey> covers;      // adopted tasks: every chunk of the file
    bool adopted = false;
    uint64_t submitted_seq = 0;  // squeue snapshots taken before submission
    bool ended() const { return state >= TaskState::kEnded; }
  };
  using TaskPtr = std::shared_ptr<Task>;
  struct Batch {
    int64_t study = 0;
    std::string name, job_id, array;
    std::vector<TaskPtr> tasks;
    bool cancelled = false, removed = false;
  };
  struct Delivery {
    EntryPtr entry;
    std::vector<simcore::IterationRecord> records;
    std::string path;
    double age_seconds = 0;
  };

  // What one tick saw of squeue.
  struct QueueView {
    SqueueSnapshot snap;
    bool have = false;  // squeue answered (else nothing counts as vanished)
    uint64_t seq = 0;
    const std::pair<std::string, SqueueState>* Find(
        const Task& t, const std::string& name) const;
  };
  // A live task's marker and the results of its undelivered chunks.
  struct Check {
    TaskPtr task;
    std::vector<EntryPtr> entries;
    bool has_marker = false;
    spool::Marker marker;
  };
  using Groups =
      std::vector<std::pair<std::pair<int64_t, int>, std::vector<EntryPtr>>>;
  enum class ResultRead { kNone, kDelivered, kRejected, kStalled };

  void Loop();
  // One poll, in its steps; a stalled spool ends the tick early.
  void Tick();
  void ObserveQueue(QueueView* view);
  // New chunks: those with a valid result in the spool already are
  // delivered, those an adopted task covers join it, the rest are grouped
  // by (study, attempt) to be cut into tasks.
  bool SortFresh(std::vector<Delivery>* deliveries, Groups* groups);
  void SubmitGroups(Groups groups);
  bool CheckLiveTasks(std::vector<Check>* checks,
                      std::vector<Delivery>* deliveries);
  // Settles what the checks found: delivered chunks, ended tasks (resubmitted
  // or given up); returns the batch folders to remove.
  std::vector<std::string> SettleTasks(
      const QueueView& view, std::vector<Check>& checks,
      std::vector<Delivery>& deliveries,
      std::vector<std::pair<EntryPtr, Status>>* failures);
  void HandOver(std::vector<Delivery> deliveries);
  // Reads, decodes and checks the chunk's result file; a bad one is moved
  // aside (SPOOL/rejected/) and the reason kept on the entry.
  ResultRead ReadResult(const EntryPtr& e, Delivery* d);
  // Why the task ended with `t.entries` undelivered, for logs and the study.
  std::string EndReason(const Task& t, const Check& ch) const;
  // Submits a study's chunks (entries of one attempt) as one array.
  void SubmitBatch(int64_t study, const std::string& owner, int attempt,
                   std::vector<std::vector<EntryPtr>> tasks);
  Status WriteBatchFiles(int64_t study, const std::string& dir,
                         const std::string& owner, int attempt,
                         const std::vector<std::vector<EntryPtr>>& tasks);
  bool Snapshot(SqueueSnapshot* out);
  void Adopt();  // the spool's unfinished tasks, at Start
  std::string JobName(int64_t study, const std::string& batch) const;
  std::string StudyPath(int64_t study) const;
  std::string ResultPath(const Chunk& chunk) const;
  int ChunksPerTask(const Chunk& chunk) const;
  void Settle(std::vector<std::pair<EntryPtr, Status>> outcomes);
  void Log(const std::string& line);

  // [s] the length of a task when --slurm-chunks-per-task is not given.
  static constexpr double kTaskSeconds = 180;

  const SlurmOptions options_;
  std::map<std::string, std::string> accounts_;
  Done done_;
  SpoolIo io_;

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<EntryPtr> queue_;  // waiting to be cut into tasks; mu_
  std::deque<std::pair<EntryPtr, int>> retry_;  // (entry, next attempt); mu_
  int forming_ = 0;      // entries taken from queue_ by the tick; mu_
  int64_t k_hint_ = 64;  // chunks of the next task, for FreeSlots; mu_
  std::map<int64_t, std::vector<EntryPtr>> all_;   // by study; mu_
  std::set<int64_t> cancelled_;                    // mu_
  std::map<int64_t, std::vector<TaskPtr>> tasks_;  // live tasks; mu_
  std::map<int64_t, std::deque<Batch>> batches_;   // for Jobs(); mu_
  std::vector<TaskPtr> adopted_;                   // unclaimed; mu_
  uint64_t snapshot_seq_ = 0;                      // mu_
  bool stopping_ = false, abandoned_ = false;      // mu_
  bool kick_ = false;       // Execute gave new chunks; mu_
  uint64_t batch_seq_ = 0;  // mu_
  std::thread thread_;

  // Counters for /metrics; mu_.
  uint64_t tasks_submitted_ = 0, tasks_failed_ = 0, tasks_resubmitted_ = 0,
           results_ingested_ = 0, results_rejected_ = 0, submit_errors_ = 0,
           spool_stalls_ = 0;
  int tasks_running_ = 0, tasks_pending_ = 0;
  double ingest_seconds_sum_ = 0;
};

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_SLURM_EXECUTOR_H_
