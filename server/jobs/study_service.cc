#include "jobs/study_service.h"

#include <algorithm>

#include "simcore/format.h"
#include "study/clock.h"
#include "study/cost_model.h"
#include "study/request_hash.h"

namespace platoonlab::jobs {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kRateWindow = std::chrono::seconds(10);

}  // namespace

StudyService::StudyService(store::Writer* writer, store::ReadPool* reads,
                           ChunkExecutor* executor, ServiceOptions options,
                           EventLog log)
    : writer_(writer),
      reads_(reads),
      executor_(executor),
      options_(options),
      max_in_flight_(kInFlightPerWorker * std::max(1, executor->parallelism())),
      log_(std::move(log)) {}

StudyService::~StudyService() { Shutdown(std::chrono::milliseconds(0)); }

Status StudyService::Start(const std::function<bool()>& stop_requested) {
  auto stopping = [&] { return stop_requested && stop_requested(); };
  std::vector<study::StudyRow> active;
  Status s = reads_->With(
      [&](store::StudyStore& st) { return st.ActiveStudies(&active); });
  if (!s.ok()) return s;
  // Every unfinished study is queued before the first chunk is handed out, so
  // that they start in fair order.
  for (const study::StudyRow& row : active) {
    if (stopping()) return Status::Ok();
    auto plan = std::make_shared<study::StudyPlan>();
    s = study::PlanFromRow(row, plan.get());
    if (!s.ok()) {
      const std::string error = s.ToString();
      bool changed = false;
      if (writer_
              ->Run([&](store::StudyStore& st) {
                return st.MarkFailed(row.id, error, study::NowUtc(), &changed);
              })
              .ok() &&
          changed) {
        log_("study " + std::to_string(row.id) + " failed: " + error);
      }
      continue;
    }
    std::vector<store::LedgerEntry> done;
    s = reads_->With(
        [&](store::StudyStore& st) { return st.Ledger(row.id, &done); });
    if (!s.ok()) return s;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (row.status == study::StudyStatus::kRunning) started_[row.id] = true;
    }
    log_("study " + std::to_string(row.id) + " resumed (" +
         study::Name(row.status) + ", " + std::to_string(row.iterations_done) +
         "/" + std::to_string(row.iterations_total) + " iterations stored)");
    Queue(plan, done);
  }
  if (stopping()) return Status::Ok();
  std::vector<std::pair<store::ChunkKey, int>> suspects;
  s = reads_->With(
      [&](store::StudyStore& st) { return st.UnfinishedAttempts(&suspects); });
  if (!s.ok()) return s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [key, attempts] : suspects) suspects_.push_back(key);
    isolating_ = !suspects_.empty();
  }
  if (!suspects.empty()) {
    log_(std::to_string(suspects.size()) +
         " chunk(s) were running when the server last stopped uncleanly: "
         "each runs alone first");
  }
  s = executor_->Start([this](ChunkResult result, const Status& status) {
    OnChunkDone(std::move(result), status);
  });
  if (!s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  started_executor_ = true;
  DispatchLocked();
  return Status::Ok();
}

void StudyService::Queue(std::shared_ptr<const study::StudyPlan> plan,
                         const std::vector<store::LedgerEntry>& done) {
  std::lock_guard<std::mutex> lock(mu_);
  scheduler_.Add(std::move(plan), done);
  DispatchLocked();
}

void StudyService::Shutdown(std::chrono::milliseconds grace) {
  std::unique_lock<std::mutex> lock(mu_);
  stopping_ = true;
  if (!idle_cv_.wait_for(lock, grace, [&] { return chunks_in_flight_ == 0; })) {
    // The rest is abandoned and recomputed after a restart; commits held back
    // by a storage fault are given up (their chunks rerun too).
    lock.unlock();
    executor_->Abandon();
    writer_->StopRetrying();
    lock.lock();
    idle_cv_.wait(lock, [&] { return chunks_in_flight_ == 0; });
  }
  const bool started = started_executor_;
  started_executor_ = false;
  lock.unlock();
  if (started) executor_->Stop();
}

namespace {

// "chunk TKED at MPR 0.5, iterations 8..15": for the error of a study whose
// chunk keeps killing the process.
std::string ChunkName(const Chunk& c) {
  return "chunk " + std::string(simcore::AlgorithmName(c.algorithm)) +
         " at MPR " + simcore::FormatNumber(c.mpr) + ", iterations " +
         std::to_string(c.first) + ".." + std::to_string(c.first + c.count - 1);
}

store::ChunkKey KeyOf(const Chunk& c) {
  return {c.plan->id, c.point_index, c.first};
}

}  // namespace

void StudyService::DispatchLocked() {
  if (stopping_ || !started_executor_ || writer_->degraded()) return;
  if (isolating_) {
    if (chunks_in_flight_ > 0) return;  // a suspect runs alone
    while (!suspects_.empty()) {
      const store::ChunkKey key = suspects_.front();
      suspects_.pop_front();
      std::optional<Chunk> chunk =
          scheduler_.Take(key.study_id, key.point_index, key.first);
      if (!chunk) continue;  // no longer pending
      StartChunkLocked(std::move(*chunk));
      return;
    }
    isolating_ = false;
  }
  // Chunks wait for their attempt's commit (one writer transaction, behind
  // the commits of others, which wait a few ms for company: store/writer.cc),
  // and their records for theirs: a look-ahead keeps the workers busy
  // meanwhile. As before, two chunks per worker beyond the free slots and at
  // most kInFlightPerWorker in flight; beyond that, up to kAheadPerWorker
  // while the work in flight is predicted under kLookAheadSeconds and its
  // records under kLookAheadBytes per worker: the short chunks of a fast
  // algorithm (~1 ms each) then cover the commits' latency, while a slow
  // one's (TKED's) do not commit the fair order seconds ahead and a big
  // platoon's do not hold more records than before (nor while a storage
  // fault holds the commits back). An executor that counts no attempts gets
  // exactly its free slots, so the fair order is decided as late as possible.
  const int workers = std::max(1, executor_->parallelism());
  const bool look_ahead = executor_->counts_attempts();
  // FreeSlots is asked again after every chunk: an executor that groups
  // chunks into tasks knows the size of a task only from the chunks it is
  // given.
  for (;;) {
    const int room =
        executor_->FreeSlots() - starting_ + (look_ahead ? 2 * workers : 0);
    const bool slot = room > 0 && chunks_in_flight_ < max_in_flight_;
    const bool ahead =
        look_ahead && chunks_in_flight_ < kAheadPerWorker * workers &&
        in_flight_s_ < kLookAheadSeconds * workers &&
        in_flight_bytes_ < kLookAheadBytes * static_cast<double>(workers);
    if (!slot && !ahead) return;
    std::optional<Chunk> chunk = scheduler_.Next();
    if (!chunk) return;
    StartChunkLocked(std::move(*chunk));
  }
}

void StudyService::StartChunkLocked(Chunk chunk) {
  const int64_t id = chunk.plan->id;
  const simcore::Params& params = chunk.plan->params_at(chunk.mpr_index);
  chunk.predicted_s = PredictedSeconds(params, chunk.algorithm, chunk.count);
  chunk.predicted_bytes = static_cast<double>(
      study::ChunkPeakBytes(chunk.algorithm, params, chunk.count));
  ++in_flight_[id];
  ++chunks_in_flight_;
  in_flight_s_ += chunk.predicted_s;
  in_flight_bytes_ += chunk.predicted_bytes;
  ++starting_;
  if (!started_[id]) {
    started_[id] = true;
    writer_->Submit(
        [id, changed = std::make_shared<bool>(false)](store::StudyStore& st) {
          return st.MarkRunning(id, study::NowUtc(), changed.get());
        },
        [this, id](const Status& s) {
          if (s.ok()) log_("study " + std::to_string(id) + " running");
        });
  }
  if (!executor_->counts_attempts()) {
    --starting_;
    executor_->Execute(std::move(chunk));
    return;
  }
  auto outcome = std::make_shared<store::AttemptOutcome>();
  // (Named before the chunk moves into the second argument.)
  const store::ChunkKey key = KeyOf(chunk);
  std::string what = ChunkName(chunk);
  writer_->SubmitDurable(
      [key, what = std::move(what), outcome](store::StudyStore& st) {
        return st.StartAttempt(key, what, study::NowUtc(), outcome.get());
      },
      [this, c = std::move(chunk), outcome](const Status& s) mutable {
        OnAttemptStarted(std::move(c), s, *outcome);
      });
}

void StudyService::OnAttemptStarted(Chunk chunk, const Status& s,
                                    const store::AttemptOutcome& outcome) {
  const int64_t id = chunk.plan->id;
  std::unique_lock<std::mutex> lock(mu_);
  --starting_;
  if (s.ok() && outcome.gave_up) {
    scheduler_.Remove(id);
    started_.erase(id);
    DropLocked(chunk, /*release_attempt=*/false);
    lock.unlock();
    log_("study " + std::to_string(id) + " failed: " + ChunkName(chunk) +
         " was started " + std::to_string(outcome.attempt) +
         " times without finishing");
    return;
  }
  if (!s.ok() || stopping_ || dismissed_.count(id) > 0) {
    DropLocked(chunk, /*release_attempt=*/s.ok());
    return;
  }
  if (outcome.attempt > 1) {
    log_("study " + std::to_string(id) + ": " + ChunkName(chunk) +
         ", attempt " + std::to_string(outcome.attempt) + " of " +
         std::to_string(store::kMaxChunkAttempts));
  }
  executor_->Execute(std::move(chunk));
  DispatchLocked();  // after a storage fault passed, nothing else may call it
}

void StudyService::EndInFlightLocked(const Chunk& chunk) {
  --chunks_in_flight_;
  in_flight_s_ = chunks_in_flight_ > 0 ? in_flight_s_ - chunk.predicted_s : 0.0;
  in_flight_bytes_ =
      chunks_in_flight_ > 0 ? in_flight_bytes_ - chunk.predicted_bytes : 0.0;
}

void StudyService::DropLocked(const Chunk& chunk, bool release_attempt) {
  const int64_t id = chunk.plan->id;
  if (release_attempt && executor_->counts_attempts()) {
    writer_->SubmitDurable(
        [key = KeyOf(chunk)](store::StudyStore& st) {
          return st.ReleaseAttempt(key);
        },
        nullptr);
  }
  if (--in_flight_[id] == 0) {
    in_flight_.erase(id);
    dismissed_.erase(id);
  }
  EndInFlightLocked(chunk);
  idle_cv_.notify_all();
  DispatchLocked();
}

void StudyService::OnChunkDone(ChunkResult result, const Status& status) {
  const Chunk& chunk = result.chunk;
  if (!status.ok()) {
    // Abandoned on purpose (cancelled, shutting down): not committed, so the
    // ledger leaves it for the next run, and the attempt does not count.
    // Any other error is the executor giving up on it (e.g. a cluster task
    // failed too often): the study fails with what the executor knows.
    const int64_t id = chunk.plan->id;
    const bool failed = status.code() != Status::Code::kCancelled;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (failed) {
        scheduler_.Remove(id);
        started_.erase(id);
      }
      DropLocked(chunk, /*release_attempt=*/true);
    }
    if (failed) {
      // The executor's other chunks of the study are of no use now.
      executor_->Cancel(id);
      MarkFailedAndLog(id, status.message());
    }
    return;
  }
  auto write = std::make_shared<store::ChunkWrite>(
      MakeChunkWrite(chunk.plan->id, chunk.point_index, chunk.algorithm,
                     chunk.mpr_index, chunk.mpr, std::move(result.records)));
  auto outcome = std::make_shared<store::ChunkOutcome>();
  // Durable: a storage fault holds the commit back until it passes.
  writer_->SubmitDurable(
      [write, outcome](store::StudyStore& st) {
        return st.CommitChunk(*write, study::NowUtc(), outcome.get());
      },
      [this, c = chunk, outcome, write](const Status& s) {
        OnCommitted(c, s, *outcome, write);
      });
  std::lock_guard<std::mutex> lock(mu_);
  DispatchLocked();  // a slot of the executor is free
}

void StudyService::OnCommitted(const Chunk& chunk, const Status& s,
                               const store::ChunkOutcome& outcome,
                               std::shared_ptr<const store::ChunkWrite> write) {
  const int64_t id = chunk.plan->id;
  bool failed = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (--in_flight_[id] == 0) {
      in_flight_.erase(id);
      dismissed_.erase(id);
    }
    EndInFlightLocked(chunk);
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
    DispatchLocked();
  }
  if (s.ok() && outcome.written && on_chunk_committed_)
    on_chunk_committed_(std::move(write));
  if (outcome.completed) {
    log_("study " + std::to_string(id) + " successful (" +
         std::to_string(outcome.iterations_done) + " iterations)");
    if (on_successful_) on_successful_(id);
  }
  if (failed) {
    // The executor's other chunks of the study are of no use now (a
    // cluster's jobs are cancelled).
    executor_->Cancel(id);
    MarkFailedAndLog(id, "storing chunk failed: " + s.message());
  }
}

Status StudyService::Submit(const study::StudySpec& spec,
                            const std::string& owner,
                            const std::string& idempotency_key,
                            SubmitResult* result, int64_t* id,
                            StoredQuota* quota) {
  const std::string now = study::NowUtc();
  study::StudyRow row = study::NewStudyRow(spec, owner, now);
  if (row.iterations_total > options_.max_study_iterations) {
    *result = SubmitResult::kTooManyIterations;
    return Status::Ok();
  }
  const std::string hash =
      idempotency_key.empty() ? "" : study::RequestHash(spec);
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
    // What the owner keeps, read in the transaction that inserts: two
    // submissions cannot both take the last place.
    StoredQuota q;
    r = ReadStoredQuota(st, owner, &q);
    if (!r.ok()) return r;
    if (quota) *quota = q;
    if (q.use.studies >= q.max_studies) {
      *result = SubmitResult::kTooManyStoredStudies;
      return Status::Ok();
    }
    if (q.use.bytes >= q.max_bytes) {
      *result = SubmitResult::kTooManyStoredBytes;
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
  auto plan = std::make_shared<study::StudyPlan>();
  s = study::PlanFromRow(row, plan.get());
  if (!s.ok()) return s;
  log_("study " + std::to_string(*id) + " accepted (owner " + owner + ", " +
       std::to_string(row.iterations_total) + " iterations)");
  Queue(plan, {});
  return Status::Ok();
}

void StudyService::MarkFailedAndLog(int64_t id, const std::string& error) {
  // Logged once stored, and only when the study was still active: a cancel
  // that came first keeps it dismissed, and the log says nothing else.
  auto changed = std::make_shared<bool>(false);
  writer_->Submit(
      [id, error, changed](store::StudyStore& st) {
        return st.MarkFailed(id, error, study::NowUtc(), changed.get());
      },
      [this, id, error, changed](const Status& s) {
        if (!s.ok()) {
          log_("study " + std::to_string(id) + " could not be marked failed (" +
               error + "): " + s.ToString());
        } else if (*changed) {
          log_("study " + std::to_string(id) + " failed: " + error);
        }
      });
}

Status StudyService::ReadStoredQuota(store::StudyStore& st,
                                     const std::string& owner,
                                     StoredQuota* out) const {
  std::optional<store::OwnerQuota> over;
  Status s = st.GetOwnerQuota(owner, &over);
  if (!s.ok()) return s;
  out->max_studies = over && over->max_studies
                         ? *over->max_studies
                         : options_.max_stored_studies_per_owner;
  out->max_bytes = over && over->max_bytes
                       ? *over->max_bytes
                       : options_.max_stored_bytes_per_owner;
  return st.StoredUseOf(owner, &out->use);
}

Status StudyService::StoredQuotaOf(const std::string& owner, StoredQuota* out) {
  return reads_->With(
      [&](store::StudyStore& st) { return ReadStoredQuota(st, owner, out); });
}

Status StudyService::Cancel(int64_t id, bool purge, CancelResult* result) {
  Status s = writer_->Run([&](store::StudyStore& st) {
    std::optional<study::StudyRow> row;
    Status r = st.GetStudy(id, &row);
    if (!r.ok()) return r;
    if (!row) {
      *result = CancelResult::kNotFound;
      return Status::Ok();
    }
    bool changed = false;
    r = st.Dismiss(id, study::NowUtc(), &changed);
    if (!r.ok()) return r;
    if (changed) {
      *result = CancelResult::kDismissed;
    } else if (row->status == study::StudyStatus::kDismissed) {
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
      if (in_flight_.count(id) > 0) dismissed_.insert(id);
    }
    executor_->Cancel(id);
    log_("study " + std::to_string(id) + " dismissed" +
         (purge ? " and purged" : ""));
  } else if (purge && *result == CancelResult::kAlreadyDismissed) {
    // A failed study may still have work at the executor (jobs a cluster
    // had not ended): cancelled with the purge.
    executor_->Cancel(id);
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
  out.workers = executor_->parallelism();
  out.writer_batches = writer_->batches();
  out.writer_ops = writer_->ops();
  out.storage = writer_->health();
  return out;
}

}  // namespace platoonlab::jobs
