#include "jobs/slurm_executor.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "jobs/subprocess.h"
#include "simcore/catalogue.h"
#include "study/config_json.h"

namespace platoonlab::jobs {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr auto kCommandTimeout = std::chrono::seconds(30);
// Finished batches kept per study for the study resource.
constexpr size_t kBatchesShown = 20;

// [s] per vehicle-step, a local estimate (SD/DB/SMC on one core of a 2020s
// machine); a slow algorithm's (the catalogue's chunk size class: TKED's
// optimisations) costs about 2000 times more (jobs/chunk.h).
constexpr double kSecondsPerVehicleStep = 25e-9;
constexpr double kTkedFactor = 2000.0;

Status Gone() {
  return Status::Cancelled("chunk",
                           "abandoned (the study was cancelled or the server "
                           "is stopping)");
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(c));
  return s;
}

std::string Trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
    s.pop_back();
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

bool ParseAccountMap(const std::string& text,
                     std::map<std::string, std::string>* out,
                     std::string* error) {
  out->clear();
  if (text.empty()) return true;
  if (text.find('=') == std::string::npos) {
    (*out)["*"] = text;
    return true;
  }
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      *error = "'" + item +
               "' is not OWNER=ACCOUNT (use ACCOUNT alone, or "
               "owner=account,...,*=account)";
      return false;
    }
    (*out)[item.substr(0, eq)] = item.substr(eq + 1);
    start = end + 1;
  }
  return true;
}

int DefaultChunksPerTask(const study::StudyPlan& plan,
                         simcore::Algorithm algorithm, double target_seconds) {
  const simcore::Params& p = plan.params;
  const double steps = std::ceil(p.time.t_max_s / p.time.dt_s);
  double chunk_seconds = static_cast<double>(ChunkSizeFor(algorithm)) *
                         p.platoon.n_vehicles * steps * kSecondsPerVehicleStep;
  if (simcore::AlgorithmInfoOf(algorithm).chunk_size_class ==
      simcore::ChunkSizeClass::kSlow)
    chunk_seconds *= kTkedFactor;
  const double n = std::floor(target_seconds / std::max(chunk_seconds, 1e-9));
  return static_cast<int>(
      std::clamp(n, 1.0, static_cast<double>(kMaxChunksPerTask)));
}

SlurmExecutor::SlurmExecutor(SlurmOptions options)
    : options_(std::move(options)) {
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

std::string SlurmExecutor::AccountFor(const std::string& owner) const {
  auto it = accounts_.find(owner);
  if (it == accounts_.end()) it = accounts_.find("*");
  return it == accounts_.end() ? "" : it->second;
}

int SlurmExecutor::ChunksPerTask(const Chunk& c) const {
  if (options_.chunks_per_task > 0) return options_.chunks_per_task;
  // Tasks of minutes, but a study spreads over every task slot.
  const study::StudyPlan& plan = *c.plan;
  int64_t chunks = 0;
  for (simcore::Algorithm a : plan.algorithms) {
    const int64_t size = ChunkSizeFor(a);
    chunks += static_cast<int64_t>(plan.mprs.size()) *
              ((plan.iterations + size - 1) / size);
  }
  const int64_t m = std::max(1, options_.max_running);
  const int64_t spread = std::max<int64_t>(1, (chunks + m - 1) / m);
  return static_cast<int>(std::min<int64_t>(
      spread, DefaultChunksPerTask(plan, c.algorithm, kTaskSeconds)));
}

Status SlurmExecutor::Start(Done done) {
  done_ = std::move(done);
  std::error_code ec;
  fs::create_directories(options_.spool + "/" + options_.server_id, ec);
  if (ec)
    return Status::IoError("--spool", options_.spool + ": " + ec.message());
  Adopt();
  thread_ = std::thread([this] { Loop(); });
  return Status::Ok();
}

void SlurmExecutor::Adopt() {
  // Tasks without a marker may still be queued or running: their chunks are
  // attached to them instead of being submitted again, if squeue still knows
  // them (decided at the first snapshot).
  std::error_code ec;
  const fs::path root = options_.spool + "/" + options_.server_id;
  std::vector<TaskPtr> found;
  for (const auto& study_dir : fs::directory_iterator(root, ec)) {
    if (!study_dir.is_directory()) continue;
    std::error_code ec2;
    for (const auto& batch_dir : fs::directory_iterator(study_dir, ec2)) {
      const std::string batch = batch_dir.path().filename().string();
      if (!batch_dir.is_directory() || batch.empty() || batch[0] != 'b')
        continue;
      std::error_code ec3;
      for (const auto& f : fs::directory_iterator(batch_dir, ec3)) {
        if (f.path().extension() != ".task") continue;
        const std::string path = f.path().string();
        if (fs::exists(spool::MarkerPathOf(path), ec3)) continue;
        std::string text;
        spool::Task t;
        if (!spool::ReadFileBounded(path, spool::kMaxTaskBytes, &text).ok() ||
            !spool::ParseTask(text, &t).ok() ||
            t.server_id != options_.server_id) {
          continue;
        }
        auto task = std::make_shared<Task>();
        task->study = t.study_id;
        task->batch = batch;
        task->index = std::atoi(f.path().stem().string().c_str());
        task->attempt = t.attempt;
        task->adopted = true;
        for (const spool::TaskChunk& c : t.chunks)
          task->covers.insert({t.study_id, c.point_index, c.first});
        found.push_back(std::move(task));
      }
    }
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
      t->ended = true;
    }
    tasks_.erase(study_id);
    for (const TaskPtr& t : adopted_) {
      if (t->study == study_id && !t->job_id.empty()) jobs.insert(t->job_id);
    }
    std::erase_if(adopted_,
                  [&](const TaskPtr& t) { return t->study == study_id; });
    for (Batch& b : batches_[study_id]) {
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
  // Its task files and results are of no use now.
  std::error_code ec;
  fs::remove_all(StudyPath(study_id), ec);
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
  if (thread_.joinable()) thread_.join();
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

bool SlurmExecutor::Snapshot(Snap* out) {
  out->clear();
  CommandResult r;
  Status s = RunProgram(
      {options_.squeue, "--me", "--noheader", "--array", "--format=%i|%T|%j"},
      kCommandTimeout, &r);
  if (!s.ok() || r.exit_code != 0) {
    Log("squeue failed: " + (s.ok() ? Trim(r.err) : s.ToString()));
    return false;
  }
  const std::string prefix = "platoonlab-" + options_.server_id + "-";
  size_t start = 0;
  while (start < r.out.size()) {
    size_t end = r.out.find('\n', start);
    if (end == std::string::npos) end = r.out.size();
    const std::string line = r.out.substr(start, end - start);
    start = end + 1;
    const size_t bar1 = line.find('|');
    const size_t bar2 = line.find('|', bar1 + 1);
    if (bar1 == std::string::npos || bar2 == std::string::npos) continue;
    const std::string id = Trim(line.substr(0, bar1));
    const std::string state = Lower(line.substr(bar1 + 1, bar2 - bar1 - 1));
    const std::string name = Trim(line.substr(bar2 + 1));
    if (name.rfind(prefix, 0) != 0) continue;
    const size_t us = id.find('_');
    if (us == std::string::npos) continue;
    const std::string index = id.substr(us + 1);
    if (index.empty() || !std::isdigit(static_cast<unsigned char>(index[0])))
      continue;  // "123_[4-7]": -r lists pending tasks one by one
    (*out)[name][std::atoi(index.c_str())] = {id.substr(0, us), state};
  }
  return true;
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
  Snap snap;
  const bool have = Snapshot(&snap);
  uint64_t seq = 0;
  auto find = [&](const Task& t) -> const std::pair<std::string, std::string>* {
    auto it = snap.find(JobName(t.study, t.batch));
    if (it == snap.end()) return nullptr;
    auto jt = it->second.find(t.index);
    return jt == it->second.end() ? nullptr : &jt->second;
  };
  std::vector<std::pair<EntryPtr, Status>> gone;
  {
    std::lock_guard<std::mutex> lock(mu_);
    seq = ++snapshot_seq_;
    int running = 0, pending = 0;
    if (have) {
      for (auto& [study, tasks] : tasks_) {
        for (const TaskPtr& t : tasks) {
          if (const auto* hit = find(*t)) {
            t->job_id = hit->first;
            t->state = hit->second;
          }
          if (t->state == "running" || t->state == "completing")
            ++running;
          else
            ++pending;
        }
      }
      for (const TaskPtr& t : adopted_) {
        if (const auto* hit = find(*t)) {
          t->job_id = hit->first;
          t->state = hit->second;
        } else {
          t->ended = true;  // not in the queue: nothing to adopt
        }
      }
      std::erase_if(adopted_, [](const TaskPtr& t) { return t->ended; });
      tasks_running_ = running;
      tasks_pending_ = pending;
    }
    // Settled entries leave the registry.
    for (auto it = all_.begin(); it != all_.end();) {
      std::erase_if(it->second, [](const EntryPtr& e) { return e->settled; });
      it = it->second.empty() ? all_.erase(it) : std::next(it);
    }
  }

  // 2. New chunks: delivered already (a result in the spool), covered by an
  //    adopted task still queued, or cut into new tasks.
  std::vector<std::pair<EntryPtr, int>> fresh;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (EntryPtr& e : queue_) fresh.emplace_back(std::move(e), 1);
    queue_.clear();
    for (auto& r : retry_) fresh.push_back(std::move(r));
    retry_.clear();
    forming_ = static_cast<int>(fresh.size());
  }
  std::vector<Delivery> deliveries;
  std::vector<bool> ready(fresh.size(), false);
  for (size_t i = 0; i < fresh.size(); ++i) {
    const Chunk& c = fresh[i].first->chunk;
    const std::string path = ResultPath(c);
    std::string bytes;
    Delivery d;
    if (spool::ReadFileBounded(path, spool::kMaxResultBytes, &bytes).ok() &&
        spool::DecodeResult(bytes, c.plan->id, c.point_index, c.first, c.count,
                            &d.records)
            .ok()) {
      d.entry = fresh[i].first;
      d.path = path;
      deliveries.push_back(std::move(d));
      ready[i] = true;
    }
  }
  // Groups of (study, attempt), in the fair order the chunks came in.
  std::vector<std::pair<std::pair<int64_t, int>, std::vector<EntryPtr>>> groups;
  int free_tasks = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    forming_ = 0;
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
      auto it = std::find_if(groups.begin(), groups.end(),
                             [&](const auto& x) { return x.first == g; });
      if (it == groups.end()) {
        groups.push_back({g, {}});
        it = std::prev(groups.end());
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

  // 3. Live tasks: markers first (a marker is written after every result of
  //    its task), then results.
  struct Check {
    TaskPtr task;
    std::vector<EntryPtr> entries;
    bool has_marker = false;
    spool::Marker marker;
  };
  std::vector<Check> checks;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& [study, tasks] : tasks_) {
      for (const TaskPtr& t : tasks)
        checks.push_back({t, t->entries, false, {}});
    }
  }
  for (Check& ch : checks) {
    const std::string task_path = StudyPath(ch.task->study) + "/" +
                                  ch.task->batch + "/" +
                                  std::to_string(ch.task->index) + ".task";
    std::string text;
    if (spool::ReadFileBounded(spool::MarkerPathOf(task_path), 1 << 16, &text)
            .ok()) {
      ch.has_marker = spool::ParseMarker(text, &ch.marker).ok();
      if (!ch.has_marker) ch.marker = {"failed", "unreadable marker"};
      ch.has_marker = true;
    }
    for (const EntryPtr& e : ch.entries) {
      const Chunk& c = e->chunk;
      const std::string path = ResultPath(c);
      std::string bytes;
      Status s = spool::ReadFileBounded(path, spool::kMaxResultBytes, &bytes);
      if (!s.ok()) continue;
      Delivery d;
      s = spool::DecodeResult(bytes, c.plan->id, c.point_index, c.first,
                              c.count, &d.records);
      if (!s.ok()) {
        // Not ingested: the chunk counts as undelivered.
        Log(path + ": " + s.message() + " (removed)");
        std::error_code ec;
        fs::remove(path, ec);
        std::lock_guard<std::mutex> lock(mu_);
        ++results_rejected_;
        continue;
      }
      struct stat st {};
      if (stat(path.c_str(), &st) == 0) {
        const double mtime = static_cast<double>(st.st_mtim.tv_sec) +
                             static_cast<double>(st.st_mtim.tv_nsec) * 1e-9;
        d.age_seconds =
            std::max(0.0, static_cast<double>(NowMs()) / 1e3 - mtime);
      }
      d.entry = e;
      d.path = path;
      deliveries.push_back(std::move(d));
    }
  }
  std::vector<std::pair<EntryPtr, Status>> failures;
  std::vector<std::string> finished_batches;
  {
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
      if (t.ended) continue;  // cancelled meanwhile
      std::erase_if(t.entries, [&](const EntryPtr& e) {
        return e->settled || delivered.count(e.get());
      });
      const bool in_queue = find(t) != nullptr;
      const bool vanished = have && !in_queue && t.submitted_seq < seq;
      if (!ch.has_marker && !vanished) continue;
      t.ended = true;
      if (t.entries.empty()) continue;
      ++tasks_failed_;
      t.failed = true;
      const std::string where =
          "slurm task " +
          (t.job_id.empty() ? JobName(t.study, t.batch) : t.job_id) + "_" +
          std::to_string(t.index);
      const std::string what =
          !ch.has_marker ? where +
                               " left the queue without its results (node "
                               "failure, preemption, time limit or killed)"
          : ch.marker.state == "ok"
              ? where + " ended without a valid result for " +
                    std::to_string(t.entries.size()) + " chunks"
              : where + " failed: " + ch.marker.message;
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
          failures.emplace_back(
              e, Status::Internal(
                     "slurm", what + " (attempt " + std::to_string(t.attempt) +
                                  " of " +
                                  std::to_string(options_.max_attempts) + ")"));
        }
      }
      t.entries.clear();
    }
    for (auto it = tasks_.begin(); it != tasks_.end();) {
      std::erase_if(it->second, [](const TaskPtr& t) { return t->ended; });
      it = it->second.empty() ? tasks_.erase(it) : std::next(it);
    }
    // A batch whose tasks all ended well has nothing left to look at.
    for (auto& [study, batches] : batches_) {
      for (Batch& b : batches) {
        if (b.removed || b.cancelled) continue;
        bool all_ok = true;
        for (const TaskPtr& t : b.tasks) all_ok &= t->ended && !t->failed;
        if (all_ok) {
          b.removed = true;
          finished_batches.push_back(StudyPath(study) + "/" + b.name);
        }
      }
    }
    if (!retry_.empty()) cv_.notify_all();
  }
  for (Delivery& d : deliveries) {
    if (!d.entry) continue;
    done_(ChunkResult{d.entry->chunk, std::move(d.records)}, Status::Ok());
    std::error_code ec;
    fs::remove(d.path, ec);
  }
  Settle(std::move(failures));
  for (const std::string& dir : finished_batches) {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
}

void SlurmExecutor::SubmitBatch(int64_t study, const std::string& owner,
                                int attempt,
                                std::vector<std::vector<EntryPtr>> tasks) {
  const auto& plan = *tasks.front().front()->chunk.plan;
  std::string name;
  {
    std::lock_guard<std::mutex> lock(mu_);
    name = "b" + std::to_string(NowMs()) + "-" + std::to_string(++batch_seq_);
  }
  const std::string dir = StudyPath(study) + "/" + name;
  std::error_code ec;
  fs::create_directories(dir, ec);
  fs::create_directories(StudyPath(study) + "/results", ec);
  Status s = ec ? Status::IoError(dir, ec.message()) : Status::Ok();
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
      t.chunks.push_back(
          {c.point_index, c.algorithm, c.mpr_index, c.mpr, c.first, c.count});
    }
    s = spool::WriteFileAtomic(dir + "/" + std::to_string(i) + ".task",
                               spool::TaskToJson(t));
  }
  if (s.ok()) {
    s = spool::WriteFileAtomic(
        dir + "/run.sh",
        "#!/bin/sh\n# One array task of a platoonlab study (docs/cluster.md).\n"
        "exec " +
            ShellQuote(options_.worker_program) + " worker --spool " +
            ShellQuote(options_.spool) + " --task " + ShellQuote(dir) +
            "/\"$SLURM_ARRAY_TASK_ID\".task\n");
  }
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
    const std::string account = AccountFor(owner);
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
    bool running = false, pending = false, failed = false, all_ended = true;
    for (const TaskPtr& t : b.tasks) {
      if (t->ended) {
        failed |= t->failed;
        continue;
      }
      all_ended = false;
      if (t->state == "running" || t->state == "completing")
        running = true;
      else
        pending = true;
    }
    std::string state = b.cancelled ? "cancelled"
                        : running   ? "running"
                        : pending   ? "pending"
                        : failed    ? "failed"
                                    : "finished";
    if (!all_ended && b.cancelled) state = "cancelled";
    out.push_back({b.job_id, b.array, state});
  }
  return out;
}

std::string SlurmExecutor::MetricsText() {
  std::lock_guard<std::mutex> lock(mu_);
  std::string out;
  char buf[256];
  auto line = [&](const char* name, const char* help, const char* type,
                  double v) {
    std::snprintf(buf, sizeof buf, "# HELP %s %s\n# TYPE %s %s\n%s %.10g\n",
                  name, help, name, type, name, v);
    out += buf;
  };
  line("platoonlab_slurm_tasks_submitted_total",
       "Array tasks submitted with sbatch.", "counter",
       static_cast<double>(tasks_submitted_));
  line("platoonlab_slurm_tasks_running", "Array tasks running (last squeue).",
       "gauge", tasks_running_);
  line("platoonlab_slurm_tasks_pending", "Array tasks queued (last squeue).",
       "gauge", tasks_pending_);
  line("platoonlab_slurm_tasks_failed_total",
       "Array tasks that ended with chunks undelivered.", "counter",
       static_cast<double>(tasks_failed_));
  line("platoonlab_slurm_tasks_resubmitted_total",
       "Failed or vanished tasks submitted again.", "counter",
       static_cast<double>(tasks_resubmitted_));
  line("platoonlab_slurm_submit_errors_total", "sbatch calls that failed.",
       "counter", static_cast<double>(submit_errors_));
  line("platoonlab_slurm_results_rejected_total",
       "Result files refused (checksum, format).", "counter",
       static_cast<double>(results_rejected_));
  line("platoonlab_slurm_ingest_latency_seconds_sum",
       "Seconds from a result file's arrival to its hand-off to the writer.",
       "counter", ingest_seconds_sum_);
  line("platoonlab_slurm_ingest_latency_seconds_count",
       "Result files handed to the writer.", "counter",
       static_cast<double>(results_ingested_));
  return out;
}

}  // namespace platoonlab::jobs
