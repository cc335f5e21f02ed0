#include "api/summary_cache.h"

#include <algorithm>
#include <cstdio>

#include "api/study_resource.h"
#include "api/summary_json.h"
#include "simcore/stats.h"

namespace platoonlab::api {

std::string BodyEtag(const std::string& body) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : body) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "\"%016llx\"", static_cast<unsigned long long>(h));
  return buf;
}

SummaryCache::SummaryCache(store::ReadPool* reads) : reads_(reads) {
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

void SummaryCache::Forget(int64_t study_id) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_.erase(study_id);
}

Status SummaryCache::Get(const store::StudyRow& study,
                         std::shared_ptr<const SummaryDoc>* out) {
  const bool active = study.status == "accepted" || study.status == "running";
  {
    std::lock_guard<std::mutex> lock(mu_);
    Entry& e = entries_[study.id];
    if (e.doc && e.doc->iterations_done == study.iterations_done &&
        e.doc->status == study.status) {
      *out = e.doc;
      return Status::Ok();
    }
    // A running study's partial summary may lag a little behind its progress:
    // the previous one is served while the next one is built in the background.
    if (e.doc && active) {
      const auto refresh = std::max<std::chrono::steady_clock::duration>(kPartialRefresh,
                                                                         5 * e.build_time);
      if (!e.building && std::chrono::steady_clock::now() - e.built >= refresh) {
        e.building = true;
        wanted_.push_back(study);
        cv_.notify_one();
      }
      *out = e.doc;
      return Status::Ok();
    }
    e.building = true;
  }
  return Refresh(study, out);
}

Status SummaryCache::Refresh(const store::StudyRow& study,
                             std::shared_ptr<const SummaryDoc>* out) {
  std::shared_ptr<const SummaryDoc> doc;
  const auto start = std::chrono::steady_clock::now();
  Status s = Build(study, &doc);
  std::lock_guard<std::mutex> lock(mu_);
  Entry& e = entries_[study.id];
  e.building = false;
  if (!s.ok()) return s;
  // A slower build of an older state must not replace a newer document.
  if (!e.doc || e.doc->iterations_done <= doc->iterations_done) {
    e.doc = doc;
    e.built = std::chrono::steady_clock::now();
    e.build_time = e.built - start;
  }
  *out = doc;
  return Status::Ok();
}

void SummaryCache::RefreshLoop() {
  for (;;) {
    store::StudyRow study;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !wanted_.empty(); });
      if (stopping_) return;
      study = std::move(wanted_.front());
      wanted_.pop_front();
    }
    std::shared_ptr<const SummaryDoc> ignored;
    (void)Refresh(study, &ignored);
  }
}

Status SummaryCache::Build(const store::StudyRow& study,
                           std::shared_ptr<const SummaryDoc>* out) {
  StudyPlan plan;
  Status s = PlanFromRow(study, &plan);
  if (!s.ok()) return s;
  std::vector<simcore::SummaryPoint> points;
  const bool complete = study.status == "successful";
  s = reads_->With([&](store::StudyStore& st) {
    for (simcore::Algorithm a : plan.algorithms) {
      for (size_t m = 0; m < plan.mprs.size(); ++m) {
        simcore::PointAggregator agg(plan.params, a, plan.mprs[m]);
        Status r = st.ForEachRecord(study.id, simcore::AlgorithmName(a), static_cast<int>(m),
                                    [&](const simcore::IterationRecord& rec) { agg.Add(rec); });
        if (!r.ok()) return r;
        if (complete || agg.iterations() > 0) points.push_back(agg.Finish());
      }
    }
    return Status::Ok();
  });
  if (!s.ok()) return s;
  auto doc = std::make_shared<SummaryDoc>();
  doc->body = SummaryText(plan.seed, plan.params, points, !complete);
  doc->etag = BodyEtag(doc->body);
  doc->iterations_done = study.iterations_done;
  doc->status = study.status;
  *out = std::move(doc);
  return Status::Ok();
}

}  // namespace platoonlab::api
