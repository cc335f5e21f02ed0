// Which chunk runs next: owners take turns (round robin), and so do the studies
// of one owner, so a small study submitted behind a huge one starts at once.
// Work is what the ledger does not cover, cut into chunks of one (algorithm,
// MPR) point. Not thread-safe: the StudyService guards it.
#ifndef PLATOONLAB_JOBS_FAIR_SCHEDULER_H_
#define PLATOONLAB_JOBS_FAIR_SCHEDULER_H_

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "jobs/chunk.h"
#include "store/study_store.h"
#include "study/study_plan.h"

namespace platoonlab::jobs {

class FairScheduler {
 public:
  // Queues what `done` (the study's ledger) does not cover.
  void Add(std::shared_ptr<const study::StudyPlan> plan,
           const std::vector<store::LedgerEntry>& done);
  // Drops the study's chunks not yet handed out.
  void Remove(int64_t study_id);
  // The next chunk in fair order, if any.
  std::optional<Chunk> Next();
  // The chunk of `study_id` that starts at iteration `first` of point
  // `point_index`, out of turn (a chunk to run alone after a crash), if it is
  // still pending.
  std::optional<Chunk> Take(int64_t study_id, int point_index, int64_t first);

  bool Contains(int64_t study_id) const { return studies_.count(study_id) > 0; }
  int64_t pending_chunks() const;  // chunks not yet handed out
  size_t active_owners() const { return owners_.size(); }

 private:
  struct Range {
    int point_index;
    int64_t from, to;  // [from, to)
  };
  struct Pending {
    std::shared_ptr<const study::StudyPlan> plan;
    std::deque<Range> ranges;
  };
  std::map<int64_t, Pending> studies_;
  // Owners in turn order; each with its studies in turn order.
  std::deque<std::pair<std::string, std::deque<int64_t>>> owners_;
};

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_FAIR_SCHEDULER_H_
