// The retention sweep of `serve --retention-days D`: a background thread that
// purges dismissed and failed studies that finished more than D days ago
// (their records, ledger and claims; the row stays, marked purged), one log
// line per purge. It sweeps at Start() and then every D/10 (at least 1 s, at
// most an hour), through the study service's own purge.
#ifndef PLATOONLAB_JOBS_RETENTION_SWEEP_H_
#define PLATOONLAB_JOBS_RETENTION_SWEEP_H_

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "jobs/study_service.h"

namespace platoonlab::jobs {

class RetentionSweep {
 public:
  RetentionSweep(StudyService* service, store::ReadPool* reads,
                 double retention_days, EventLog log);
  ~RetentionSweep();  // Stop()
  RetentionSweep(const RetentionSweep&) = delete;
  RetentionSweep& operator=(const RetentionSweep&) = delete;

  void Start();
  void Stop();  // idempotent; a sweep under way ends after its current purge
  // One sweep: purges every study past the retention; how many.
  int SweepOnce();

 private:
  void Loop();

  StudyService* service_;
  store::ReadPool* reads_;
  const double retention_s_;
  const std::chrono::milliseconds interval_;
  EventLog log_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;  // mu_
  std::thread thread_;
};

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_RETENTION_SWEEP_H_
