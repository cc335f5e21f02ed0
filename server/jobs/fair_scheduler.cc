#include "jobs/fair_scheduler.h"

#include <algorithm>

namespace platoonlab::jobs {

void FairScheduler::Add(std::shared_ptr<const study::StudyPlan> plan,
                        const std::vector<store::LedgerEntry>& done) {
  const int64_t id = plan->id;
  Pending p;
  for (int point = 0; point < plan->points(); ++point) {
    // The ledger is ordered by (point, first); walk the gaps between its
    // entries.
    int64_t at = 0;
    for (const store::LedgerEntry& e : done) {
      if (e.point_index != point) continue;
      if (e.first > at) p.ranges.push_back({point, at, e.first});
      at = std::max(at, e.first + e.count);
    }
    if (at < plan->iterations)
      p.ranges.push_back({point, at, plan->iterations});
  }
  if (p.ranges.empty()) return;
  p.plan = std::move(plan);
  const std::string owner = p.plan->owner;
  studies_[id] = std::move(p);
  for (auto& [name, ids] : owners_) {
    if (name == owner) {
      ids.push_back(id);
      return;
    }
  }
  owners_.push_back({owner, {id}});
}

void FairScheduler::Remove(int64_t study_id) {
  studies_.erase(study_id);
  for (auto it = owners_.begin(); it != owners_.end();) {
    auto& ids = it->second;
    ids.erase(std::remove(ids.begin(), ids.end(), study_id), ids.end());
    it = ids.empty() ? owners_.erase(it) : it + 1;
  }
}

std::optional<Chunk> FairScheduler::Next() {
  while (!owners_.empty()) {
    auto owner = std::move(owners_.front());
    owners_.pop_front();
    auto& ids = owner.second;
    if (ids.empty()) continue;
    const int64_t id = ids.front();
    ids.pop_front();
    auto it = studies_.find(id);
    if (it == studies_.end() || it->second.ranges.empty()) {
      if (it != studies_.end()) studies_.erase(it);
      if (!ids.empty()) owners_.push_front(std::move(owner));
      continue;
    }
    Pending& p = it->second;
    Range& r = p.ranges.front();
    Chunk c;
    c.plan = p.plan;
    c.point_index = r.point_index;
    c.algorithm = p.plan->algorithm_of(r.point_index);
    c.mpr_index = p.plan->mpr_index_of(r.point_index);
    c.mpr = p.plan->mpr_of(c.mpr_index);
    c.first = r.from;
    c.count = std::min(ChunkSizeFor(c.algorithm), r.to - r.from);
    r.from += c.count;
    if (r.from >= r.to) p.ranges.pop_front();
    if (p.ranges.empty()) {
      studies_.erase(it);
    } else {
      ids.push_back(id);  // this owner's next turn goes to its next study
    }
    if (!ids.empty())
      owners_.push_back(std::move(owner));  // the next owner's turn
    return c;
  }
  return std::nullopt;
}

std::optional<Chunk> FairScheduler::Take(int64_t study_id, int point_index,
                                         int64_t first) {
  auto it = studies_.find(study_id);
  if (it == studies_.end()) return std::nullopt;
  Pending& p = it->second;
  for (auto r = p.ranges.begin(); r != p.ranges.end(); ++r) {
    if (r->point_index != point_index || first < r->from || first >= r->to)
      continue;
    Chunk c;
    c.plan = p.plan;
    c.point_index = point_index;
    c.algorithm = p.plan->algorithm_of(point_index);
    c.mpr_index = p.plan->mpr_index_of(point_index);
    c.mpr = p.plan->mpr_of(c.mpr_index);
    c.first = first;
    c.count = std::min(ChunkSizeFor(c.algorithm), r->to - first);
    // What is left of the range: before the chunk and after it.
    const Range before{point_index, r->from, first};
    const Range after{point_index, first + c.count, r->to};
    r = p.ranges.erase(r);
    if (after.from < after.to) r = p.ranges.insert(r, after);
    if (before.from < before.to) p.ranges.insert(r, before);
    if (p.ranges.empty()) studies_.erase(it);  // Next() skips its owner entry
    return c;
  }
  return std::nullopt;
}

int64_t FairScheduler::pending_chunks() const {
  int64_t n = 0;
  for (const auto& [id, p] : studies_) {
    for (const Range& r : p.ranges) {
      const int64_t size = ChunkSizeFor(p.plan->algorithm_of(r.point_index));
      n += (r.to - r.from + size - 1) / size;
    }
  }
  return n;
}

}  // namespace platoonlab::jobs
