#include "jobs/slurm_executor.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "jobs/spool_check.h"
#include "jobs/spool_fs.h"
#include "jobs/subprocess.h"
#include "simcore/catalogue.h"
#include "study/config_json.h"
#include "study/prometheus_text.h"

namespace platoonlab::jobs {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr auto kCommandTimeout = std::chrono::seconds(30);
// Finished batches kept per study for the study resource.
constexpr size_t kBatchesShown = 20;

// "chunk SD at MPR 0.5, iterations 0..63"
std::string ChunkName(const Chunk& c) {
  char mpr[32];
  std::snprintf(mpr, sizeof mpr, "%g", c.mpr);
  return "chunk " + std::string(simcore::AlgorithmName(c.algorithm)) +
         " at MPR " + mpr + ", iterations " + std::to_string(c.first) + ".." +
         std::to_string(c.first + c.count - 1);
}

bool IsStalled(const Status& s) { return s.code() == Status::Code::kBusy; }

Status Gone() {
  return Status::Cancelled("chunk",
                           "abandoned (the study was cancelled or the server "
                           "is stopping)");
}

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int DefaultChunksPerTask(const study::StudyPlan& plan,
                         simcore::Algorithm algorithm, double target_seconds) {
  const double chunk_seconds =
      PredictedSeconds(plan.params, algorithm, ChunkSizeFor(algorithm));
  const double n = std::floor(target_seconds / std::max(chunk_seconds, 1e-9));
  return static_cast<int>(
      std::clamp(n, 1.0, static_cast<double>(kMaxChunksPerTask)));
}

SlurmExecutor::SlurmExecutor(SlurmOptions options)
    : options_(std::move(options)), io_(options_.spool_deadline) {
  std::string error;
  (void)ParseAccountMap(options_.account, &accounts_, &error);
  k_hint_ = options_.chunks_per_task > 0 ? options_.chunks_per_task : 64;
}

SlurmExecutor::~SlurmExecutor() {
  Abandon();
  Stop();
}

int SlurmExecutor::parallelism() const {
  const int k = options_.chunks_per_task > 0 ? options_.chunks_per_task
                                             : kMaxChunksPerTask;
  return std::max(1, options_.max_running) * k;
}

void SlurmExecutor::Log(const std::string& line) {
  if (options_.log) options_.log("slurm: " + line);
}

std::string SlurmExecutor::JobName(int64_t study,
                                   const std::string& batch) const {
  return "platoonlab-" + options_.server_id + "-s" + std::to_string(study) +
         "-" + batch;
}

std::string SlurmExecutor::StudyPath(int64_t study) const {
  return options_.spool + "/" + spool::StudyDir(options_.server_id, study);
}

std::string SlurmExecutor::ResultPath(const Chunk& c) const {
  return StudyPath(c.plan->id) + "/results/" +
         spool::ResultName(c.point_index, c.first);
}

int SlurmExecutor::ChunksPerTask(const Chunk& c) const {
  if (options_.chunks_per_task > 0) return options_.chunks_per_task;
  // Tasks of minutes, but a study spreads over every task slot.
  const study::StudyPlan& plan = *c.plan;
  int64_t chunks = 0;
  for (simcore::Algorithm a : plan.algorithms) {
    const int64_t size = ChunkSizeFor(a);
    chunks += static_cast<int64_t>(plan.grid_points()) *
              ((plan.iterations + size - 1) / size);
  }
  const int64_t m = std::max(1, options_.max_running);
  const int64_t spread = std::max<int64_t>(1, (chunks + m - 1) / m);
  return static_cast<int>(std::min<int64_t>(
      spread, DefaultChunksPerTask(plan, c.algorithm, kTaskSeconds)));
}

Status SlurmExecutor::Start(Done done) {
  done_ = std::move(done);
  const std::string root = options_.spool + "/" + options_.server_id;
  Status s = io_.Run([root] {
    std::error_code ec;
    fs::create_directories(root, ec);
    return ec ? Status::IoError("--spool", root + ": " + ec.message())
              : Status::Ok();
  });
  if (!s.ok() && !IsStalled(s)) return s;
  if (s.ok()) Adopt();
  thread_ = std::thread([this] { Loop(); });
  return Status::Ok();
}

void SlurmExecutor::Adopt() {
  // Tasks without a marker may still be queued or running: their chunks are
  // attached to them instead of being submitted again, if squeue still knows
  // them (decided at the first snapshot). Only regular files are read.
  struct Found {
    std::vector<std::pair<std::string, spool::Task>> tasks;  // (path, task)
  };
  const std::string root = options_.spool + "/" + options_.server_id;
  Found result;
  Status s = io_.Call<Found>(
      [root](Found* out) {
        std::error_code ec;
        for (const auto& study_dir : fs::directory_iterator(root, ec)) {
          if (!study_dir.is_directory() || study_dir.is_symlink()) continue;
          std::error_code ec2;
          for (const auto& batch_dir : fs::directory_iterator(study_dir, ec2)) {
            const std::string batch = batch_dir.path().filename().string();
            if (!batch_dir.is_directory() || batch_dir.is_symlink() ||
                batch.empty() || batch[0] != 'b')
              continue;
            std::error_code ec3;
            for (const auto& f : fs::directory_iterator(batch_dir, ec3)) {
              if (f.path().extension() != ".task") continue;
              const std::string path = f.path().string();
              std::string text;
              spool::Task t;
              if (spool::ReadFileBounded(spool::MarkerPathOf(path), 1 << 16,
                                         &text)
                      .code() != Status::Code::kNotFound)
                continue;  // ended (or a marker that is not a file)
              if (!spool::ReadFileBounded(path, spool::kMaxTaskBytes, &text)
                       .ok() ||
                  !spool::ParseTask(text, &t).ok())
                continue;
              out->tasks.emplace_back(path, std::move(t));
            }
          }
        }
        return Status::Ok();
      },
      &result);
  if (!s.ok()) {
    Log("reading the spool's unfinished tasks: " + s.ToString());
    return;
  }
  std::vector<TaskPtr> found;
  for (auto& [path_text, t] : result.tasks) {
    if (t.server_id != options_.server_id) continue;
    const fs::path path(path_text);
    auto task = std::make_shared<Task>();
    task->study = t.study_id;
    task->batch = path.parent_path().filename().string();
    task->index = std::atoi(path.stem().string().c_str());
    task->attempt = t.attempt;
    task->adopted = true;
    for (const spool::TaskChunk& c : t.chunks)
      task->covers.insert({t.study_id, c.point_index, c.first});
    found.push_back(std::move(task));
  }
  if (!found.empty())
    Log(std::to_string(found.size()) + " unfinished tasks found in the spool");
  std::lock_guard<std::mutex> lock(mu_);
  adopted_ = std::move(found);
}

int SlurmExecutor::FreeSlots() {
  std::lock_guard<std::mutex> lock(mu_);
  if (stopping_ || abandoned_) return 0;
  int live = 0;
  for (const auto& [study, tasks] : tasks_)
    live += static_cast<int>(tasks.size());
  const int64_t waiting =
      static_cast<int64_t>(queue_.size() + retry_.size()) + forming_;
  const int64_t free =
      static_cast<int64_t>(std::max(0, options_.max_running - live)) * k_hint_ -
      waiting;
  return static_cast<int>(std::clamp<int64_t>(free, 0, 1 << 30));
}

void SlurmExecutor::Execute(Chunk chunk) {
  auto e = std::make_shared<Entry>();
  e->chunk = std::move(chunk);
  const int k = ChunksPerTask(e->chunk);
  std::lock_guard<std::mutex> lock(mu_);
  k_hint_ = k;
  all_[e->chunk.plan->id].push_back(e);
  queue_.push_back(std::move(e));
  kick_ = true;
  cv_.notify_all();
}

void SlurmExecutor::Settle(std::vector<std::pair<EntryPtr, Status>> outcomes) {
  for (auto& [e, status] : outcomes) done_(ChunkResult{e->chunk, {}}, status);
}

void SlurmExecutor::Cancel(int64_t study_id) {
  std::vector<std::pair<EntryPtr, Status>> dropped;
  std::set<std::string> jobs;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (EntryPtr& e : all_[study_id]) {
      if (e->settled) continue;
      e->settled = true;
      dropped.emplace_back(e, Gone());
    }
    all_.erase(study_id);
    for (const TaskPtr& t : tasks_[study_id]) {
      if (!t->job_id.empty()) jobs.insert(t->job_id);
      t->state = TaskState::kEnded;
    }
    tasks_.erase(study_id);
    for (const TaskPtr& t : adopted_) {
      if (t->study == study_id && !t->job_id.empty()) jobs.insert(t->job_id);
    }
    std::erase_if(adopted_,
                  [&](const TaskPtr& t) { return t->study == study_id; });
    // A batch cancelled before (a purge after a failure) is not asked again.
    for (Batch& b : batches_[study_id]) {
      if (b.cancelled || b.removed) continue;
      if (!b.job_id.empty()) jobs.insert(b.job_id);
      b.cancelled = true;
    }
    cancelled_.insert(study_id);
  }
  Settle(std::move(dropped));
  if (!jobs.empty()) {
    std::vector<std::string> argv = {options_.scancel};
    argv.insert(argv.end(), jobs.begin(), jobs.end());
    CommandResult r;
    Status s = RunProgram(argv, kCommandTimeout, &r);
    if (!s.ok() || r.exit_code != 0) {
      Log("scancel for study " + std::to_string(study_id) +
          " failed: " + (s.ok() ? Trim(r.err) : s.ToString()));
    } else {
      Log("study " + std::to_string(study_id) + ": scancel of " +
          std::to_string(jobs.size()) + " jobs");
    }
  }
  // Its task files and results are of no use now (removed on the spool's
  // thread: a stalled spool holds up no caller).
  io_.Post([dir = StudyPath(study_id)] {
    std::error_code ec;
    fs::remove_all(dir, ec);
    return Status::Ok();
  });
}

void SlurmExecutor::Abandon() {
  // The jobs keep running: a restarted server re-adopts them.
  std::vector<std::pair<EntryPtr, Status>> dropped;
  {
    std::lock_guard<std::mutex> lock(mu_);
    abandoned_ = true;
    for (auto& [study, entries] : all_) {
      for (EntryPtr& e : entries) {
        if (e->settled) continue;
        e->settled = true;
        dropped.emplace_back(e, Gone());
      }
    }
    all_.clear();
    queue_.clear();
    retry_.clear();
    cv_.notify_all();
  }
  if (done_) Settle(std::move(dropped));
}

void SlurmExecutor::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    cv_.notify_all();
  }
  // A spool call stuck in the kernel does not hold the poller back.
  io_.Stop();
  if (thread_.joinable()) thread_.join();
}

std::string SlurmExecutor::HealthProblem() {
  return io_.stalled() ? "spool stalled" : "";
}

void SlurmExecutor::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stopping_) {
    kick_ = false;
    lock.unlock();
    Tick();
    lock.lock();
    // New chunks are cut into tasks at once; everything else waits for the
    // next poll.
    cv_.wait_for(lock, options_.poll, [&] { return stopping_ || kick_; });
    // Chunks come in bursts (one dispatch hands out many): let the burst end
    // so that it is cut into whole tasks.
    if (kick_)
      cv_.wait_for(lock, std::chrono::milliseconds(50),
                   [&] { return stopping_; });
  }
}

bool SlurmExecutor::Snapshot(SqueueSnapshot* out) {
  out->clear();
  CommandResult r;
  Status s = RunProgram(
      {options_.squeue, "--me", "--noheader", "--array", "--format=%i|%T|%j"},
      kCommandTimeout, &r);
  if (!s.ok() || r.exit_code != 0) {
    Log("squeue failed: " + (s.ok() ? Trim(r.err) : s.ToString()));
    return false;
  }
  ParseSqueue(r.out, "platoonlab-" + options_.server_id + "-", out);
  return true;
}

const std::pair<std::string, SqueueState>* SlurmExecutor::QueueView::Find(
    const Task& t, const std::string& name) const {
  auto it = snap.find(name);
  if (it == snap.end()) return nullptr;
  auto jt = it->second.find(t.index);
  return jt == it->second.end() ? nullptr : &jt->second;
}

void SlurmExecutor::Tick() {
  {
    std::unique_lock<std::mutex> lock(mu_);
    if (abandoned_) {
      // Chunks handed over after Abandon are given up at once.
      lock.unlock();
      Abandon();
      return;
    }
  }
  // 1. What the queue holds now; results and markers are read after it, so a
  //    task absent from it and without a marker has vanished.
  QueueView view;
  ObserveQueue(&view);
  // 2. New chunks: delivered already, joined to an adopted task, or cut into
  //    new tasks.
  std::vector<Delivery> deliveries;
  Groups groups;
  const bool fresh_ok = SortFresh(&deliveries, &groups);
  if (fresh_ok) SubmitGroups(std::move(groups));
  // 3. Live tasks: markers first (a marker is written after every result of
  //    its task), then results. A stalled spool says nothing about a task:
  //    none is settled on what it could not read.
  std::vector<Check> checks;
  const bool live_ok = fresh_ok && CheckLiveTasks(&checks, &deliveries);
  if (!live_ok) checks.clear();
  std::vector<std::pair<EntryPtr, Status>> failures;
  const std::vector<std::string> finished =
      SettleTasks(view, checks, deliveries, &failures);
  HandOver(std::move(deliveries));
  Settle(std::move(failures));
  for (const std::string& dir : finished) {
    io_.Post([dir] {
      std::error_code ec;
      fs::remove_all(dir, ec);
      return Status::Ok();
    });
  }
}

void SlurmExecutor::ObserveQueue(QueueView* view) {
  view->have = Snapshot(&view->snap);
  std::lock_guard<std::mutex> lock(mu_);
  view->seq = ++snapshot_seq_;
  if (view->have) {
    int running = 0, pending = 0;
    for (auto& [study, tasks] : tasks_) {
      for (const TaskPtr& t : tasks) {
        if (const auto* hit = view->Find(*t, JobName(t->study, t->batch))) {
          t->job_id = hit->first;
          t->state = hit->second == SqueueState::kRunning ? TaskState::kRunning
                                                          : TaskState::kPending;
        }
        if (t->state == TaskState::kRunning)
          ++running;
        else
          ++pending;
      }
    }
    for (const TaskPtr& t : adopted_) {
      if (const auto* hit = view->Find(*t, JobName(t->study, t->batch))) {
        t->job_id = hit->first;
        t->state = hit->second == SqueueState::kRunning ? TaskState::kRunning
                                                        : TaskState::kPending;
      } else {
        t->state = TaskState::kEnded;  // not in the queue: nothing to adopt
      }
    }
    std::erase_if(adopted_, [](const TaskPtr& t) { return t->ended(); });
    tasks_running_ = running;
    tasks_pending_ = pending;
  }
  // Settled entries leave the registry.
  for (auto it = all_.begin(); it != all_.end();) {
    std::erase_if(it->second, [](const EntryPtr& e) { return e->settled; });
    it = it->second.empty() ? all_.erase(it) : std::next(it);
  }
}

SlurmExecutor::ResultRead SlurmExecutor::ReadResult(const EntryPtr& e,
                                                    Delivery* d) {
  const Chunk& c = e->chunk;
  struct Read {
    bool found = false;
    std::string rejected;  // why, when found and refused
    std::string stays;     // why a refused file could not be moved aside
    std::vector<simcore::IterationRecord> records;
    double mtime = 0;
  };
  const std::string path = ResultPath(c);
  const std::string rejected_dir = options_.spool + "/rejected";
  const std::string aside = rejected_dir + "/" + options_.server_id + "-s" +
                            std::to_string(c.plan->id) + "-" +
                            spool::ResultName(c.point_index, c.first) + "." +
                            std::to_string(NowMs());
  const int64_t study = c.plan->id, first = c.first, count = c.count;
  const int point = c.point_index,
            cars = c.plan->params_at(c.mpr_index).platoon.n_vehicles;
  Read r;
  Status s = io_.Call<Read>(
      [=](Read* out) {
        std::string bytes;
        Status st =
            spool::ReadFileBounded(path, spool::kMaxResultBytes, &bytes);
        if (st.code() == Status::Code::kNotFound) return Status::Ok();
        out->found = true;
        if (st.ok())
          st = spool::DecodeResult(bytes, study, point, first, count,
                                   &out->records);
        if (st.ok()) st = spool::CheckRecords(out->records, first, count, cars);
        if (!st.ok()) {
          out->rejected = st.message();
          out->records.clear();
          // Kept for whoever looks into it, out of the way of the rerun.
          std::error_code ec;
          fs::create_directories(rejected_dir, ec);
          if (rename(path.c_str(), aside.c_str()) != 0 &&
              unlink(path.c_str()) != 0) {
            out->stays = std::strerror(errno);
          }
          return Status::Ok();
        }
        struct stat info {};
        if (stat(path.c_str(), &info) == 0) {
          out->mtime = static_cast<double>(info.st_mtim.tv_sec) +
                       static_cast<double>(info.st_mtim.tv_nsec) * 1e-9;
        }
        return Status::Ok();
      },
      &r);
  if (!s.ok()) return ResultRead::kStalled;
  if (!r.found) return ResultRead::kNone;
  if (!r.rejected.empty()) {
    std::lock_guard<std::mutex> lock(mu_);
    // A file that cannot be moved is refused again at every poll: said once.
    if (!r.stays.empty() && e->rejected == r.rejected)
      return ResultRead::kRejected;
    e->rejected = r.rejected;
    ++results_rejected_;
    Log(path + ": " + r.rejected +
        (r.stays.empty() ? " (moved to " + aside
                         : " (cannot be moved aside: " + r.stays) +
        "; " + ChunkName(c) + " runs again)");
    return ResultRead::kRejected;
  }
  d->entry = e;
  d->path = path;
  d->records = std::move(r.records);
  if (r.mtime > 0)
    d->age_seconds =
        std::max(0.0, static_cast<double>(NowMs()) / 1e3 - r.mtime);
  return ResultRead::kDelivered;
}

bool SlurmExecutor::SortFresh(std::vector<Delivery>* deliveries,
                              Groups* groups) {
  std::vector<std::pair<EntryPtr, int>> fresh;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (EntryPtr& e : queue_) fresh.emplace_back(std::move(e), 1);
    queue_.clear();
    for (auto& r : retry_) fresh.push_back(std::move(r));
    retry_.clear();
    forming_ = static_cast<int>(fresh.size());
  }
  std::vector<bool> ready(fresh.size(), false);
  bool ok = true;
  for (size_t i = 0; ok && i < fresh.size(); ++i) {
    Delivery d;
    switch (ReadResult(fresh[i].first, &d)) {
      case ResultRead::kDelivered:
        deliveries->push_back(std::move(d));
        ready[i] = true;
        break;
      case ResultRead::kStalled:
        ok = false;
        break;
      case ResultRead::kNone:
      case ResultRead::kRejected:
        break;
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  forming_ = 0;
  if (!ok) {
    // Nothing is submitted while the spool stalls: back in the queue.
    ++spool_stalls_;
    for (auto it = fresh.rbegin(); it != fresh.rend(); ++it) {
      if (it->first->settled) continue;
      if (it->second == 1)
        queue_.push_front(std::move(it->first));
      else
        retry_.emplace_front(std::move(it->first), it->second);
    }
    deliveries->clear();
    return false;
  }
  for (size_t i = 0; i < fresh.size(); ++i) {
    EntryPtr& e = fresh[i].first;
    if (e->settled || ready[i]) continue;
    const Chunk& c = e->chunk;
    const ChunkKey key{c.plan->id, c.point_index, c.first};
    bool attached = false;
    if (fresh[i].second == 1) {
      for (auto it = adopted_.begin(); it != adopted_.end(); ++it) {
        if (!(*it)->covers.count(key)) continue;
        (*it)->entries.push_back(e);
        auto& live = tasks_[c.plan->id];
        if (std::find(live.begin(), live.end(), *it) == live.end())
          live.push_back(*it);
        attached = true;
        break;
      }
    }
    if (attached) continue;
    e->attempt = fresh[i].second;
    const std::pair<int64_t, int> g{c.plan->id, fresh[i].second};
    auto it = std::find_if(groups->begin(), groups->end(),
                           [&](const auto& x) { return x.first == g; });
    if (it == groups->end()) {
      groups->push_back({g, {}});
      it = std::prev(groups->end());
    }
    it->second.push_back(e);
  }
  // Claimed adopted tasks are live tasks now.
  std::erase_if(adopted_, [&](const TaskPtr& t) {
    auto live = tasks_.find(t->study);
    return live != tasks_.end() &&
           std::find(live->second.begin(), live->second.end(), t) !=
               live->second.end();
  });
  return true;
}

void SlurmExecutor::SubmitGroups(Groups groups) {
  int free_tasks = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    int live = 0;
    for (const auto& [study, tasks] : tasks_)
      live += static_cast<int>(tasks.size());
    free_tasks = std::max(0, options_.max_running - live);
  }
  // At most max_running tasks queued or running: what does not fit waits for
  // the next tick, in order.
  std::vector<std::pair<EntryPtr, int>> later;
  for (auto& [key, entries] : groups) {
    const int k = ChunksPerTask(entries.front()->chunk);
    std::vector<std::vector<EntryPtr>> tasks;
    for (EntryPtr& e : entries) {
      if (tasks.empty() || static_cast<int>(tasks.back().size()) >= k) {
        if (static_cast<int>(tasks.size()) >= free_tasks) {
          later.emplace_back(std::move(e), key.second);
          continue;
        }
        tasks.emplace_back();
      }
      tasks.back().push_back(std::move(e));
    }
    free_tasks -= static_cast<int>(tasks.size());
    if (tasks.empty()) continue;
    const std::string owner = tasks.front().front()->chunk.plan->owner;
    SubmitBatch(key.first, owner, key.second, std::move(tasks));
  }
  if (!later.empty()) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = later.rbegin(); it != later.rend(); ++it) {
      if (it->second == 1)
        queue_.push_front(std::move(it->first));
      else
        retry_.emplace_front(std::move(it->first), it->second);
    }
  }
}

bool SlurmExecutor::CheckLiveTasks(std::vector<Check>* checks,
                                   std::vector<Delivery>* deliveries) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& [study, tasks] : tasks_) {
      for (const TaskPtr& t : tasks)
        checks->push_back({t, t->entries, false, {}});
    }
  }
  for (Check& ch : *checks) {
    const std::string marker_path =
        spool::MarkerPathOf(StudyPath(ch.task->study) + "/" + ch.task->batch +
                            "/" + std::to_string(ch.task->index) + ".task");
    std::string text;
    Status s = io_.Call<std::string>(
        [marker_path](std::string* out) {
          return spool::ReadFileBounded(marker_path, 1 << 16, out);
        },
        &text);
    if (IsStalled(s) || s.code() == Status::Code::kCancelled) {
      std::lock_guard<std::mutex> lock(mu_);
      ++spool_stalls_;
      return false;
    }
    if (s.code() != Status::Code::kNotFound) {
      // A marker that is not a regular file, or unreadable, ends the task.
      ch.has_marker = true;
      if (!s.ok() || !spool::ParseMarker(text, &ch.marker).ok())
        ch.marker = {"failed", "unreadable marker"};
    }
    for (const EntryPtr& e : ch.entries) {
      Delivery d;
      const ResultRead r = ReadResult(e, &d);
      if (r == ResultRead::kStalled) {
        std::lock_guard<std::mutex> lock(mu_);
        ++spool_stalls_;
        return false;
      }
      if (r == ResultRead::kDelivered) deliveries->push_back(std::move(d));
    }
  }
  return true;
}

std::string SlurmExecutor::EndReason(const Task& t, const Check& ch) const {
  const std::string where =
      "slurm task " +
      (t.job_id.empty() ? JobName(t.study, t.batch) : t.job_id) + "_" +
      std::to_string(t.index);
  std::string what;
  if (!ch.has_marker) {
    what = where +
           " left the queue without its results (node failure, preemption, "
           "time limit or killed)";
  } else if (ch.marker.state == "ok") {
    what = where + " ended without a valid result for " +
           std::to_string(t.entries.size()) + " chunks";
  } else {
    what = where + " failed: " + ch.marker.message;
  }
  // The chunks whose result files were refused, with the reason.
  int named = 0;
  for (const EntryPtr& e : t.entries) {
    if (e->rejected.empty()) continue;
    if (named++ == 3) {
      what += "; ...";
      break;
    }
    what += "; " + ChunkName(e->chunk) + ": result rejected: " + e->rejected;
  }
  return what;
}

std::vector<std::string> SlurmExecutor::SettleTasks(
    const QueueView& view, std::vector<Check>& checks,
    std::vector<Delivery>& deliveries,
    std::vector<std::pair<EntryPtr, Status>>* failures) {
  std::vector<std::string> finished_batches;
  std::lock_guard<std::mutex> lock(mu_);
  std::set<Entry*> delivered;
  for (Delivery& d : deliveries) {
    if (d.entry->settled) {
      d.entry = nullptr;  // cancelled meanwhile
      continue;
    }
    d.entry->settled = true;
    delivered.insert(d.entry.get());
    ++results_ingested_;
    ingest_seconds_sum_ += d.age_seconds;
  }
  for (Check& ch : checks) {
    Task& t = *ch.task;
    if (t.ended()) continue;  // cancelled meanwhile
    std::erase_if(t.entries, [&](const EntryPtr& e) {
      return e->settled || delivered.count(e.get());
    });
    const bool in_queue = view.Find(t, JobName(t.study, t.batch)) != nullptr;
    const bool vanished = view.have && !in_queue && t.submitted_seq < view.seq;
    if (!ch.has_marker && !vanished) continue;
    t.state = TaskState::kEnded;
    if (t.entries.empty()) continue;
    ++tasks_failed_;
    t.state = TaskState::kFailed;
    const std::string what = EndReason(t, ch);
    if (t.attempt < options_.max_attempts) {
      ++tasks_resubmitted_;
      Log(what + "; resubmitting " + std::to_string(t.entries.size()) +
          " chunks (attempt " + std::to_string(t.attempt + 1) + " of " +
          std::to_string(options_.max_attempts) + ")");
      for (EntryPtr& e : t.entries) retry_.emplace_back(e, t.attempt + 1);
    } else {
      Log(what + "; giving up after " + std::to_string(t.attempt) +
          " attempts");
      for (EntryPtr& e : t.entries) {
        e->settled = true;
        failures->emplace_back(
            e, Status::Internal(
                   "slurm", ChunkName(e->chunk) + ": " + what + " (attempt " +
                                std::to_string(t.attempt) + " of " +
                                std::to_string(options_.max_attempts) + ")"));
      }
    }
    t.entries.clear();
  }
  for (auto it = tasks_.begin(); it != tasks_.end();) {
    std::erase_if(it->second, [](const TaskPtr& t) { return t->ended(); });
    it = it->second.empty() ? tasks_.erase(it) : std::next(it);
  }
  // A batch whose tasks all ended well has nothing left to look at.
  for (auto& [study, batches] : batches_) {
    for (Batch& b : batches) {
      if (b.removed || b.cancelled) continue;
      bool all_ok = true;
      for (const TaskPtr& t : b.tasks) all_ok &= t->state == TaskState::kEnded;
      if (all_ok) {
        b.removed = true;
        finished_batches.push_back(StudyPath(study) + "/" + b.name);
      }
    }
  }
  if (!retry_.empty()) cv_.notify_all();
  return finished_batches;
}

void SlurmExecutor::HandOver(std::vector<Delivery> deliveries) {
  for (Delivery& d : deliveries) {
    if (!d.entry) continue;
    done_(ChunkResult{d.entry->chunk, std::move(d.records)}, Status::Ok());
    io_.Post([path = d.path] {
      unlink(path.c_str());
      return Status::Ok();
    });
  }
}

Status SlurmExecutor::WriteBatchFiles(
    int64_t study, const std::string& dir, const std::string& owner,
    int attempt, const std::vector<std::vector<EntryPtr>>& tasks) {
  const auto& plan = *tasks.front().front()->chunk.plan;
  const std::string results = StudyPath(study) + "/results";
  Status s = io_.Run([dir, results] {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!ec) fs::create_directories(results, ec);
    return ec ? Status::IoError(dir, ec.message()) : Status::Ok();
  });
  const std::string config = study::ConfigToJson(plan.params).dump();
  for (size_t i = 0; s.ok() && i < tasks.size(); ++i) {
    spool::Task t;
    t.server_id = options_.server_id;
    t.study_id = study;
    t.owner = owner;
    t.seed = plan.seed;
    t.attempt = attempt;
    t.config_json = config;
    t.results_dir = spool::StudyDir(options_.server_id, study) + "/results";
    for (const EntryPtr& e : tasks[i]) {
      const Chunk& c = e->chunk;
      t.chunks.push_back({c.point_index, c.algorithm, c.mpr_index, c.mpr,
                          c.first, c.count,
                          c.plan->sweep_values_at(c.mpr_index)});
    }
    const std::string path = dir + "/" + std::to_string(i) + ".task";
    s = io_.Run([path, text = spool::TaskToJson(t)] {
      return spool::WriteFileAtomic(path, text);
    });
  }
  if (!s.ok()) return s;
  const std::string script =
      "#!/bin/sh\n# One array task of a platoonlab study (docs/cluster.md).\n"
      "exec " +
      ShellQuote(options_.worker_program) + " worker --spool " +
      ShellQuote(options_.spool) + " --task " + ShellQuote(dir) +
      "/\"$SLURM_ARRAY_TASK_ID\".task\n";
  return io_.Run([path = dir + "/run.sh", script] {
    return spool::WriteFileAtomic(path, script);
  });
}

void SlurmExecutor::SubmitBatch(int64_t study, const std::string& owner,
                                int attempt,
                                std::vector<std::vector<EntryPtr>> tasks) {
  std::string name;
  {
    std::lock_guard<std::mutex> lock(mu_);
    name = "b" + std::to_string(NowMs()) + "-" + std::to_string(++batch_seq_);
  }
  const std::string dir = StudyPath(study) + "/" + name;
  Status s = WriteBatchFiles(study, dir, owner, attempt, tasks);
  std::string job_id;
  const std::string array = "0-" + std::to_string(tasks.size() - 1) + "%" +
                            std::to_string(std::max(1, options_.max_running));
  if (s.ok()) {
    std::vector<std::string> argv = {
        options_.sbatch,
        "--parsable",
        "--array=" + array,
        "--job-name=" + JobName(study, name),
        "--output=" + dir + "/%a.log",
        "--comment=platoonlab owner " + owner,
    };
    if (!options_.partition.empty())
      argv.push_back("--partition=" + options_.partition);
    const std::string account = AccountFor(accounts_, owner);
    if (!account.empty()) argv.push_back("--account=" + account);
    argv.insert(argv.end(), options_.sbatch_args.begin(),
                options_.sbatch_args.end());
    argv.push_back(dir + "/run.sh");
    CommandResult r;
    s = RunProgram(argv, kCommandTimeout, &r);
    if (s.ok() && r.exit_code != 0) {
      s = Status::Busy("sbatch", Trim(r.err).substr(0, 500));
    } else if (s.ok()) {
      job_id = Trim(r.out.substr(0, r.out.find(';')));
      if (job_id.empty() ||
          job_id.find_first_not_of("0123456789") != std::string::npos) {
        s = Status::Internal(
            "sbatch", "unexpected answer '" + Trim(r.out).substr(0, 100) + "'");
      }
    }
  }
  bool orphan = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!s.ok()) {
      // Not a task failure: tried again at the next tick.
      ++submit_errors_;
      for (auto& chunks : tasks) {
        for (EntryPtr& e : chunks) {
          if (!e->settled) retry_.emplace_back(std::move(e), attempt);
        }
      }
    } else {
      Batch b;
      b.study = study;
      b.name = name;
      b.job_id = job_id;
      b.array = array;
      bool any = false;
      for (size_t i = 0; i < tasks.size(); ++i) {
        auto t = std::make_shared<Task>();
        t->study = study;
        t->batch = name;
        t->index = static_cast<int>(i);
        t->attempt = attempt;
        t->job_id = job_id;
        t->submitted_seq = snapshot_seq_;
        for (EntryPtr& e : tasks[i]) {
          if (!e->settled) t->entries.push_back(std::move(e));
        }
        any |= !t->entries.empty();
        b.tasks.push_back(t);
        if (!t->entries.empty()) tasks_[study].push_back(std::move(t));
      }
      orphan = !any || cancelled_.count(study) > 0;
      tasks_submitted_ += tasks.size();
      auto& list = batches_[study];
      list.push_back(std::move(b));
      while (list.size() > kBatchesShown) list.pop_front();
    }
  }
  if (!s.ok()) {
    Log("study " + std::to_string(study) + ": " + s.ToString() + " (retrying)");
    return;
  }
  Log("study " + std::to_string(study) + ": job " + job_id + " array " + array +
      " (" + std::to_string(tasks.size()) + " tasks, attempt " +
      std::to_string(attempt) + ")");
  if (orphan) {
    // Cancelled while sbatch ran.
    CommandResult r;
    (void)RunProgram({options_.scancel, job_id}, kCommandTimeout, &r);
  }
}

std::vector<ExecutorJob> SlurmExecutor::Jobs(int64_t study_id) {
  std::vector<ExecutorJob> out;
  std::lock_guard<std::mutex> lock(mu_);
  auto it = batches_.find(study_id);
  if (it == batches_.end()) return out;
  for (const Batch& b : it->second) {
    bool running = false, pending = false, failed = false;
    for (const TaskPtr& t : b.tasks) {
      switch (t->state) {
        case TaskState::kRunning:
          running = true;
          break;
        case TaskState::kPending:
          pending = true;
          break;
        case TaskState::kFailed:
          failed = true;
          break;
        case TaskState::kEnded:
          break;
      }
    }
    const char* state = b.cancelled ? "cancelled"
                        : running   ? "running"
                        : pending   ? "pending"
                        : failed    ? "failed"
                                    : "finished";
    out.push_back({b.job_id, b.array, state});
  }
  return out;
}

std::string SlurmExecutor::MetricsText() {
  std::lock_guard<std::mutex> lock(mu_);
  study::PrometheusText p;
  p.Metric("platoonlab_slurm_tasks_submitted_total",
           "Array tasks submitted with sbatch.", "counter",
           static_cast<double>(tasks_submitted_));
  p.Metric("platoonlab_slurm_tasks_running",
           "Array tasks running (last squeue).", "gauge", tasks_running_);
  p.Metric("platoonlab_slurm_tasks_pending",
           "Array tasks queued (last squeue).", "gauge", tasks_pending_);
  p.Metric("platoonlab_slurm_tasks_failed_total",
           "Array tasks that ended with chunks undelivered.", "counter",
           static_cast<double>(tasks_failed_));
  p.Metric("platoonlab_slurm_tasks_resubmitted_total",
           "Failed or vanished tasks submitted again.", "counter",
           static_cast<double>(tasks_resubmitted_));
  p.Metric("platoonlab_slurm_submit_errors_total", "sbatch calls that failed.",
           "counter", static_cast<double>(submit_errors_));
  p.Metric("platoonlab_slurm_results_rejected_total",
           "Result files refused (checksum, format, values) and moved to "
           "SPOOL/rejected/.",
           "counter", static_cast<double>(results_rejected_));
  p.Metric("platoonlab_slurm_spool_stalls_total",
           "Polls cut short by a spool call past its deadline.", "counter",
           static_cast<double>(spool_stalls_));
  p.Metric("platoonlab_slurm_spool_stalled",
           "1 while a spool call is stuck past its deadline (see /healthz).",
           "gauge", io_.stalled() ? 1 : 0);
  p.Metric(
      "platoonlab_slurm_ingest_latency_seconds_sum",
      "Seconds from a result file's arrival to its hand-off to the writer.",
      "counter", ingest_seconds_sum_);
  p.Metric("platoonlab_slurm_ingest_latency_seconds_count",
           "Result files handed to the writer.", "counter",
           static_cast<double>(results_ingested_));
  return p.str();
}

}  // namespace platoonlab::jobs
