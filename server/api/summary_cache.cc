#include "api/summary_cache.h"

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>

#include "api/summary_json.h"
#include "simcore/stats.h"
#include "study/clock.h"
#include "study/cost_model.h"
#include "study/study_plan.h"

namespace platoonlab::api {

struct SummaryCache::Aggregation {
  std::mutex mu;  // one builder at a time
  bool ready = false;
  // Estimated after each build (under `mu`); read under the cache's mu_ by
  // another schema's build, hence atomic.
  std::atomic<int64_t> bytes{0};
  study::StudyPlan plan;
  std::vector<simcore::PointAggregator>
      points;                 // algorithm-major, as the summary
  std::vector<int64_t> next;  // the next iteration each point takes
  // Per point: a chunk past `next` was committed (or may have been: before
  // the first build), so the store has records the aggregate has not taken.
  std::vector<char> behind;
  // Chunks committed while a build held `mu`, in commit order: the build
  // (or the next commit to get `mu`) adds them from memory. At most
  // kPendingRecords records wait; past that a chunk is not kept (`missed`).
  std::mutex pending_mu;  // after `mu` when both are held
  std::vector<std::shared_ptr<const store::ChunkWrite>> pending;
  int64_t pending_records = 0;
  // Chunks that came early (a gap before them), by (point, first): added
  // from memory once the gap is filled, kPendingRecords records at most
  // (past that, the point is `behind`). Guarded by `mu`.
  std::map<std::pair<size_t, int64_t>, std::shared_ptr<const store::ChunkWrite>>
      early;
  int64_t early_records = 0;
  // A chunk was committed while a build held `mu` and not kept: any point
  // may be behind.
  std::atomic<bool> missed{false};
};

namespace {
// [records] committed during a build that wait in memory for it, and early
// ones that wait for their gap (each ~5 MiB at most).
constexpr int64_t kPendingRecords = 1 << 15;
}  // namespace

std::string BodyEtag(const std::string& body) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : body) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "\"%016llx\"",
                static_cast<unsigned long long>(h));
  return buf;
}

SummaryCache::SummaryCache(store::ReadPool* reads, int64_t capacity_bytes,
                           std::chrono::steady_clock::duration partial_refresh)
    : reads_(reads),
      capacity_bytes_(capacity_bytes),
      partial_refresh_(partial_refresh) {
  refresher_ = std::thread([this] { RefreshLoop(); });
}

SummaryCache::~SummaryCache() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    cv_.notify_all();
  }
  refresher_.join();
}

int64_t SummaryCache::bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  int64_t total = 0;
  for (const auto& [id, e] : entries_) total += e.bytes;
  return total;
}

int64_t SummaryCache::evictions() const {
  std::lock_guard<std::mutex> lock(mu_);
  return evictions_;
}

void SummaryCache::EvictLocked(int64_t keep) {
  int64_t total = 0;
  for (const auto& [id, e] : entries_) total += e.bytes;
  while (total > capacity_bytes_) {
    auto victim = entries_.end();
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->first == keep || it->second.docs[0].building ||
          it->second.docs[1].building)
        continue;
      if (victim == entries_.end() ||
          it->second.last_use < victim->second.last_use)
        victim = it;
    }
    if (victim == entries_.end()) return;  // only `keep` and builds are left
    total -= victim->second.bytes;
    entries_.erase(victim);
    ++evictions_;
  }
}

std::chrono::steady_clock::duration SummaryCache::RefreshDelayLocked(
    const Doc& d) const {
  return std::max<std::chrono::steady_clock::duration>(partial_refresh_,
                                                       5 * d.refresh_time);
}

std::chrono::steady_clock::duration SummaryCache::RefreshDelay(
    int64_t study_id, int schema) const {
  schema = std::clamp(schema, kSummarySchemaMin, kSummarySchemaMax);
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(study_id);
  if (it == entries_.end()) return partial_refresh_;
  return RefreshDelayLocked(it->second.docs[schema - 1]);
}

void SummaryCache::Forget(int64_t study_id) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_.erase(study_id);
}

Status SummaryCache::Get(const study::StudyRow& study,
                         std::shared_ptr<const SummaryDoc>* out, int schema) {
  const bool active = study::IsActive(study.status);
  schema = std::clamp(schema, kSummarySchemaMin, kSummarySchemaMax);
  {
    std::lock_guard<std::mutex> lock(mu_);
    Entry& entry = entries_[study.id];
    entry.last_use = ++use_clock_;
    Doc& e = entry.docs[schema - 1];
    if (e.doc && e.doc->iterations_done == study.iterations_done &&
        e.doc->status == study.status) {
      *out = e.doc;
      return Status::Ok();
    }
    // A running study's partial summary may lag a little behind its progress:
    // the previous one is served while the next one is built in the background.
    if (e.doc && active) {
      if (!e.building &&
          std::chrono::steady_clock::now() - e.built >= RefreshDelayLocked(e)) {
        e.building = true;
        wanted_.emplace_back(study, schema);
        cv_.notify_one();
      }
      *out = e.doc;
      return Status::Ok();
    }
    e.building = true;
  }
  return Refresh(study, schema, out);
}

Status SummaryCache::Refresh(const study::StudyRow& study, int schema,
                             std::shared_ptr<const SummaryDoc>* out) {
  std::shared_ptr<Aggregation> aggregation;
  {
    std::lock_guard<std::mutex> lock(mu_);
    Entry& e = entries_[study.id];
    if (!e.aggregation) e.aggregation = std::make_shared<Aggregation>();
    aggregation = e.aggregation;
  }
  std::shared_ptr<const SummaryDoc> doc;
  // CPU time: what a build costs (its wall time under load would slow the
  // pace for nothing).
  const auto cpu_start = study::ThreadCpuTime();
  bool cold = false;
  Status s = Build(study, aggregation.get(), schema, &doc, &cold);
  const auto cpu = study::ThreadCpuTime() - cpu_start;
  const auto end = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mu_);
  Entry& entry = entries_[study.id];
  Doc& e = entry.docs[schema - 1];
  e.building = false;
  if (!s.ok()) return s;
  // The pace follows what a refresh costs: a cold build's time says how many
  // records were stored, not what the next rebuild will read.
  if (!cold) e.refresh_time = cpu;
  // A slower build of an older state must not replace a newer document.
  if (!e.doc || e.doc->iterations_done <= doc->iterations_done) {
    e.doc = doc;
    e.built = end;
  }
  // A finished study's document is final: its aggregation is not needed (a
  // later first request for the other schema aggregates anew).
  if (!study::IsActive(study.status)) entry.aggregation.reset();
  entry.bytes =
      (entry.aggregation ? aggregation->bytes.load(std::memory_order_relaxed)
                         : 0);
  for (const Doc& d : entry.docs) {
    if (d.doc) entry.bytes += static_cast<int64_t>(d.doc->body.size());
  }
  entry.last_use = ++use_clock_;
  EvictLocked(study.id);
  *out = doc;
  return Status::Ok();
}

void SummaryCache::Committed(std::shared_ptr<const store::ChunkWrite> chunk) {
  if (!chunk || chunk->records.empty()) return;
  std::shared_ptr<Aggregation> g;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = entries_.find(chunk->study_id);
    // Not kept: its first build reads the store.
    if (it == entries_.end() || !it->second.aggregation) return;
    g = it->second.aggregation;
  }
  // The writer's thread only queues the chunk (bounded; past the bound the
  // next build reads it from the store): the aggregation is the refresher's
  // work. The writer shares the cores with every HTTP thread, and adding a
  // chunk's records to the sketches on it slowed the commits, and so the
  // study, under flat-out polling.
  std::lock_guard<std::mutex> pending(g->pending_mu);
  const int64_t n = static_cast<int64_t>(chunk->records.size());
  if (g->pending_records + n > kPendingRecords) {
    g->missed = true;
    return;
  }
  g->pending.push_back(std::move(chunk));
  g->pending_records += n;
}

void SummaryCache::ExtendPending(Aggregation* g) {
  std::vector<std::shared_ptr<const store::ChunkWrite>> chunks;
  {
    std::lock_guard<std::mutex> pending(g->pending_mu);
    chunks.swap(g->pending);
    g->pending_records = 0;
  }
  for (const auto& chunk : chunks) Extend(g, chunk);
}

void SummaryCache::Extend(Aggregation* g,
                          const std::shared_ptr<const store::ChunkWrite>& c) {
  if (!g->ready) return;  // its first build reads the store
  const store::ChunkWrite& chunk = *c;
  const auto& algorithms = g->plan.algorithms;
  const auto a =
      std::find(algorithms.begin(), algorithms.end(), chunk.algorithm);
  if (a == algorithms.end() || chunk.mpr_index < 0 ||
      chunk.mpr_index >= g->plan.grid_points())
    return;
  const size_t p = static_cast<size_t>(a - algorithms.begin()) *
                       static_cast<size_t>(g->plan.grid_points()) +
                   static_cast<size_t>(chunk.mpr_index);
  if (chunk.first > g->next[p]) {
    // Early (another worker's chunk of the point is still running): it waits
    // in memory for its gap, or past the bound in the store.
    const int64_t n = static_cast<int64_t>(chunk.records.size());
    if (!g->behind[p] && g->early_records + n <= kPendingRecords &&
        g->early.emplace(std::make_pair(p, chunk.first), c).second) {
      g->early_records += n;
    } else {
      g->behind[p] = 1;
    }
    return;
  }
  if (chunk.first < g->next[p]) return;  // taken from the store already
  Take(g, p, chunk);
  // The chunks that waited for this one.
  for (auto it = g->early.find({p, g->next[p]}); it != g->early.end();
       it = g->early.find({p, g->next[p]})) {
    const std::shared_ptr<const store::ChunkWrite> waited = it->second;
    g->early_records -= static_cast<int64_t>(waited->records.size());
    g->early.erase(it);
    Take(g, p, *waited);
  }
}

void SummaryCache::Take(Aggregation* g, size_t p,
                        const store::ChunkWrite& chunk) {
  for (const simcore::IterationRecord& rec : chunk.records) {
    if (static_cast<int64_t>(rec.iteration) != g->next[p]) break;
    g->points[p].Add(rec);
    ++g->next[p];
  }
}

void SummaryCache::DropTaken(Aggregation* g) {
  for (auto it = g->early.begin(); it != g->early.end();) {
    if (it->first.second < g->next[it->first.first]) {
      g->early_records -= static_cast<int64_t>(it->second->records.size());
      it = g->early.erase(it);
    } else {
      ++it;
    }
  }
}

void SummaryCache::RefreshLoop() {
  pthread_setname_np(pthread_self(), "pl-summary");
  for (;;) {
    study::StudyRow study;
    int schema = 1;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !wanted_.empty(); });
      if (stopping_) return;
      study = std::move(wanted_.front().first);
      schema = wanted_.front().second;
      wanted_.pop_front();
    }
    std::shared_ptr<const SummaryDoc> ignored;
    (void)Refresh(study, schema, &ignored);
  }
}

Status SummaryCache::BuildFromScratch(const study::StudyRow& study,
                                      std::vector<simcore::SummaryPoint>* out,
                                      std::vector<SweepValues>* sweep) {
  study::StudyPlan plan;
  Status s = study::PlanFromRow(study, &plan);
  if (!s.ok()) return s;
  out->clear();
  if (sweep) sweep->clear();
  return reads_->With([&](store::StudyStore& st) {
    for (simcore::Algorithm a : plan.algorithms) {
      for (int m = 0; m < plan.grid_points(); ++m) {
        simcore::PointAggregator agg(plan.params_at(m), a, plan.mpr_of(m));
        Status r = st.ForEachRecord(study.id, simcore::AlgorithmName(a), m, 0,
                                    [&](const simcore::IterationRecord& rec) {
                                      agg.Add(rec);
                                      return true;
                                    });
        if (!r.ok()) return r;
        if (agg.iterations() > 0) {
          out->push_back(agg.Finish());
          if (sweep) sweep->push_back(plan.sweep_values_at(m));
        }
      }
    }
    return Status::Ok();
  });
}

Status SummaryCache::Build(const study::StudyRow& study, Aggregation* g,
                           int schema, std::shared_ptr<const SummaryDoc>* out,
                           bool* cold) {
  std::unique_lock<std::mutex> lock(g->mu);
  *cold = !g->ready;
  if (!g->ready) {
    Status s = study::PlanFromRow(study, &g->plan);
    if (!s.ok()) return s;
    for (simcore::Algorithm a : g->plan.algorithms) {
      for (int m = 0; m < g->plan.grid_points(); ++m)
        g->points.emplace_back(g->plan.params_at(m), a, g->plan.mpr_of(m));
    }
    g->next.assign(g->points.size(), 0);
    g->behind.assign(g->points.size(), 1);  // everything stored so far
    g->ready = true;
  }
  const study::StudyPlan& plan = g->plan;
  const bool successful = study.status == study::StudyStatus::kSuccessful;
  const bool active = study::IsActive(study.status);
  std::vector<simcore::SummaryPoint> points;
  std::vector<SweepValues> sweep;  // per point, a sweep study's
  Status s;
  if (active || successful) {
    // Records are added in iteration order; a point stops at its first gap (a
    // chunk still running) and goes on from there next time. Only the points
    // that have records in the store the aggregate has not taken are read:
    // every one at the first build, later those a chunk came early to, and
    // at the end any whose last chunks have not been added yet.
    const size_t n_mprs = static_cast<size_t>(plan.grid_points());
    ExtendPending(g);
    const bool missed = g->missed.exchange(false);
    s = reads_->With([&](store::StudyStore& st) {
      for (size_t p = 0; p < g->points.size(); ++p) {
        if (!missed && !g->behind[p] &&
            !(successful && g->next[p] < plan.iterations))
          continue;
        const char* alg = simcore::AlgorithmName(plan.algorithms[p / n_mprs]);
        bool gap = false;
        Status r = st.ForEachRecord(
            study.id, alg, static_cast<int>(p % n_mprs), g->next[p],
            [&](const simcore::IterationRecord& rec) {
              if (static_cast<int64_t>(rec.iteration) != g->next[p]) {
                gap = true;
                return false;
              }
              g->points[p].Add(rec);
              ++g->next[p];
              return true;
            });
        if (!r.ok()) return r;
        g->behind[p] = gap ? 1 : 0;
      }
      return Status::Ok();
    });
    if (!s.ok()) return s;
    DropTaken(g);  // early chunks the store has given since
    // What was committed while the store was read: from memory.
    ExtendPending(g);
    bool complete = true;
    for (int64_t n : g->next) complete = complete && n == plan.iterations;
    if (successful && !complete) {
      *cold = true;
      s = BuildFromScratch(
          study, &points,
          &sweep);  // not expected: a successful study has no gaps
    } else {
      for (size_t p = 0; p < g->points.size(); ++p) {
        if (successful || g->next[p] > 0) {
          points.push_back(g->points[p].Finish());
          sweep.push_back(plan.sweep_values_at(static_cast<int>(p % n_mprs)));
        }
      }
    }
  } else {
    // Dismissed or failed: every record kept, gaps and all.
    *cold = true;
    s = BuildFromScratch(study, &points, &sweep);
  }
  if (!s.ok()) return s;
  // Each point's aggregate as it holds it (its sketches' pages included), and
  // the per-point bookkeeping.
  int64_t held = static_cast<int64_t>(
      g->next.capacity() * sizeof(int64_t) + g->behind.capacity() +
      g->points.capacity() * sizeof(simcore::PointAggregator));
  for (const simcore::PointAggregator& p : g->points)
    held += p.bytes() - static_cast<int64_t>(sizeof(p));
  g->bytes.store(held, std::memory_order_relaxed);
  lock.unlock();  // the text needs the points only: commits go on meanwhile
  auto doc = std::make_shared<SummaryDoc>();
  doc->body = SummaryText(plan.seed, plan.params, points, !successful, schema,
                          plan.sweep.empty() ? nullptr : &sweep);
  doc->etag = BodyEtag(doc->body);
  doc->iterations_done = study.iterations_done;
  doc->status = study.status;
  *out = std::move(doc);
  return Status::Ok();
}

}  // namespace platoonlab::api
