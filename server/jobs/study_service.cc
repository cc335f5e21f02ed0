#include "jobs/study_service.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>

#include "simcore/simulation.h"

namespace platoonlab::jobs {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kRateWindow = std::chrono::seconds(10);
constexpr int kWorkerNice = 10;

}  // namespace

StudyService::StudyService(store::Writer* writer, store::ReadPool* reads,
                           ServiceOptions options, EventLog log)
    : writer_(writer), reads_(reads), options_(options), log_(std::move(log)) {}

StudyService::~StudyService() { Shutdown(std::chrono::milliseconds(0)); }

Status StudyService::Start() {
  std::vector<store::StudyRow> active;
  Status s = reads_->With(
      [&](store::StudyStore& st) { return st.ActiveStudies(&active); });
  if (!s.ok()) return s;
  for (const store::StudyRow& row : active) {
    auto plan = std::make_shared<api::StudyPlan>();
    s = api::PlanFromRow(row, plan.get());
    if (!s.ok()) {
      const std::string error = s.ToString();
      (void)writer_->Run([&](store::StudyStore& st) {
        return st.MarkFailed(row.id, error, api::NowUtc());
      });
      log_("study " + std::to_string(row.id) + " failed: " + error);
      continue;
    }
    std::vector<store::LedgerEntry> done;
    s = reads_->With(
        [&](store::StudyStore& st) { return st.Ledger(row.id, &done); });
    if (!s.ok()) return s;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (row.status == "running") started_[row.id] = true;
    }
    log_("study " + std::to_string(row.id) + " resumed (" + row.status + ", " +
         std::to_string(row.iterations_done) + "/" +
         std::to_string(row.iterations_total) + " iterations stored)");
    Queue(plan, done);
  }
  const int n = std::max(1, options_.workers);
  for (int i = 0; i < n; ++i)
    workers_.emplace_back([this, i] { WorkerLoop(i); });
  return Status::Ok();
}

void StudyService::Queue(std::shared_ptr<const api::StudyPlan> plan,
                         const std::vector<store::LedgerEntry>& done) {
  std::lock_guard<std::mutex> lock(mu_);
  scheduler_.Add(std::move(plan), done);
  work_cv_.notify_all();
}

void StudyService::Shutdown(std::chrono::milliseconds grace) {
  std::unique_lock<std::mutex> lock(mu_);
  if (!stopping_) {
    stopping_ = true;
    work_cv_.notify_all();
  }
  if (!idle_cv_.wait_for(lock, grace, [&] { return chunks_in_flight_ == 0; })) {
    abort_ = true;  // the rest is abandoned and recomputed after a restart
    idle_cv_.wait(lock, [&] { return chunks_in_flight_ == 0; });
  }
  lock.unlock();
  for (auto& t : workers_) {
    if (t.joinable()) t.join();
  }
  workers_.clear();
}

void StudyService::WorkerLoop(int /*index*/) {
  // Simulation yields the CPU to the request threads: the API stays responsive
  // with every core busy (Linux: a thread's own nice value).
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)),
                    kWorkerNice);
  std::shared_ptr<const api::StudyPlan> sim_plan;
  std::unique_ptr<simcore::Simulator> sim;
  const int64_t max_in_flight = 4 * std::max(1, options_.workers);
  for (;;) {
    std::optional<Chunk> chunk;
    bool first = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      work_cv_.wait(lock, [&] {
        if (stopping_) return true;
        if (chunks_in_flight_ >= max_in_flight)
          return false;  // the writer is behind
        chunk = scheduler_.Next();
        return chunk.has_value();
      });
      if (stopping_) return;
      const int64_t id = chunk->plan->id;
      ++in_flight_[id];
      ++chunks_in_flight_;
      first = !started_[id];
      started_[id] = true;
    }
    const int64_t id = chunk->plan->id;
    if (first) {
      writer_->Submit(
          [id, changed = std::make_shared<bool>(false)](store::StudyStore& st) {
            return st.MarkRunning(id, api::NowUtc(), changed.get());
          },
          [this, id](const Status& s) {
            if (s.ok()) log_("study " + std::to_string(id) + " running");
          });
    }
    if (sim_plan != chunk->plan) {
      sim = std::make_unique<simcore::Simulator>(chunk->plan->params);
      sim_plan = chunk->plan;
    }
    auto write = std::make_shared<store::ChunkWrite>();
    write->study_id = id;
    write->point_index = chunk->point_index;
    write->algorithm = chunk->algorithm;
    write->mpr_index = chunk->mpr_index;
    write->mpr = chunk->mpr;
    write->first = chunk->first;
    write->records.resize(static_cast<size_t>(chunk->count));
    bool abandoned = false;
    for (int64_t i = 0; i < chunk->count; ++i) {
      if (abort_.load(std::memory_order_relaxed)) {
        abandoned = true;
        break;
      }
      sim->Run(chunk->algorithm, chunk->mpr,
               static_cast<uint64_t>(chunk->plan->seed),
               static_cast<uint64_t>(chunk->first + i), &write->records[i]);
    }
    if (abandoned) {
      std::lock_guard<std::mutex> lock(mu_);
      if (--in_flight_[id] == 0) in_flight_.erase(id);
      --chunks_in_flight_;
      idle_cv_.notify_all();
      continue;
    }
    auto outcome = std::make_shared<store::ChunkOutcome>();
    writer_->Submit(
        [write, outcome](store::StudyStore& st) {
          return st.CommitChunk(*write, api::NowUtc(), outcome.get());
        },
        [this, c = *chunk, outcome](const Status& s) {
          OnCommitted(c, s, *outcome);
        });
  }
}

void StudyService::OnCommitted(const Chunk& chunk, const Status& s,
                               const store::ChunkOutcome& outcome) {
  const int64_t id = chunk.plan->id;
  bool failed = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (--in_flight_[id] == 0) in_flight_.erase(id);
    --chunks_in_flight_;
    if (s.ok() && outcome.written) {
      committed_ += chunk.count;
      recent_.emplace_back(Clock::now(), chunk.count);
    }
    if (!s.ok() && !stopping_) {
      failed = true;
      scheduler_.Remove(id);
    }
    if (outcome.completed) started_.erase(id);
    idle_cv_.notify_all();
    work_cv_.notify_all();
  }
  if (outcome.completed) {
    log_("study " + std::to_string(id) + " successful (" +
         std::to_string(outcome.iterations_done) + " iterations)");
  }
  if (failed) {
    const std::string error = "storing chunk failed: " + s.message();
    log_("study " + std::to_string(id) + " failed: " + error);
    writer_->Submit(
        [id, error](store::StudyStore& st) {
          return st.MarkFailed(id, error, api::NowUtc());
        },
        nullptr);
  }
}

Status StudyService::Submit(const api::StudySpec& spec,
                            const std::string& owner,
                            const std::string& idempotency_key,
                            SubmitResult* result, int64_t* id) {
  const std::string now = api::NowUtc();
  store::StudyRow row = api::NewStudyRow(spec, owner, now);
  if (row.iterations_total > options_.max_study_iterations) {
    *result = SubmitResult::kTooManyIterations;
    return Status::Ok();
  }
  const std::string hash =
      idempotency_key.empty() ? "" : api::RequestHash(spec);
  const int64_t max_active = options_.max_active_studies;
  Status s = writer_->Run([&](store::StudyStore& st) {
    if (!idempotency_key.empty()) {
      std::optional<std::pair<std::string, int64_t>> seen;
      Status r = st.FindIdempotencyKey(owner, idempotency_key, &seen);
      if (!r.ok()) return r;
      if (seen) {
        *result = seen->first == hash ? SubmitResult::kReplayed
                                      : SubmitResult::kKeyConflict;
        *id = seen->second;
        return Status::Ok();
      }
    }
    int64_t active = 0;
    Status r = st.CountActive(owner, &active);
    if (!r.ok()) return r;
    if (active >= max_active) {
      *result = SubmitResult::kTooManyActive;
      return Status::Ok();
    }
    r = st.InsertStudy(row, id);
    if (!r.ok()) return r;
    if (!idempotency_key.empty()) {
      r = st.InsertIdempotencyKey(owner, idempotency_key, hash, *id, now);
      if (!r.ok()) return r;
    }
    *result = SubmitResult::kCreated;
    return Status::Ok();
  });
  if (!s.ok() || *result != SubmitResult::kCreated) return s;
  row.id = *id;
  auto plan = std::make_shared<api::StudyPlan>();
  s = api::PlanFromRow(row, plan.get());
  if (!s.ok()) return s;
  log_("study " + std::to_string(*id) + " accepted (owner " + owner + ", " +
       std::to_string(row.iterations_total) + " iterations)");
  Queue(plan, {});
  return Status::Ok();
}

Status StudyService::Cancel(int64_t id, bool purge, CancelResult* result) {
  Status s = writer_->Run([&](store::StudyStore& st) {
    std::optional<store::StudyRow> row;
    Status r = st.GetStudy(id, &row);
    if (!r.ok()) return r;
    if (!row) {
      *result = CancelResult::kNotFound;
      return Status::Ok();
    }
    bool changed = false;
    r = st.Dismiss(id, api::NowUtc(), &changed);
    if (!r.ok()) return r;
    if (changed) {
      *result = CancelResult::kDismissed;
    } else if (row->status == "dismissed") {
      *result = CancelResult::kAlreadyDismissed;
    } else if (!purge) {
      *result =
          CancelResult::kFinished;  // successful or failed: nothing to stop
      return Status::Ok();
    } else {
      *result = CancelResult::kAlreadyDismissed;
    }
    return purge ? st.PurgeRecords(id) : Status::Ok();
  });
  if (!s.ok()) return s;
  if (*result == CancelResult::kDismissed) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      scheduler_.Remove(id);
      started_.erase(id);
    }
    log_("study " + std::to_string(id) + " dismissed" +
         (purge ? " and purged" : ""));
  } else if (purge && *result == CancelResult::kAlreadyDismissed) {
    log_("study " + std::to_string(id) + " purged");
  }
  return Status::Ok();
}

StudyService::Stats StudyService::stats() {
  Stats out;
  std::lock_guard<std::mutex> lock(mu_);
  const auto now = Clock::now();
  while (!recent_.empty() && now - recent_.front().first > kRateWindow)
    recent_.pop_front();
  int64_t sum = 0;
  for (const auto& [t, n] : recent_) sum += n;
  out.pending_chunks = scheduler_.pending_chunks();
  out.chunks_in_flight = chunks_in_flight_;
  out.iterations_committed = committed_;
  out.iterations_per_second =
      static_cast<double>(sum) /
      std::chrono::duration<double>(kRateWindow).count();
  out.workers = std::max(1, options_.workers);
  out.writer_batches = writer_->batches();
  out.writer_ops = writer_->ops();
  return out;
}

}  // namespace platoonlab::jobs
