#include "jobs/retention_sweep.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "study/clock.h"

namespace platoonlab::jobs {
namespace {

constexpr int kBatch = 100;  // studies read per query of a sweep

std::chrono::milliseconds IntervalOf(double retention_s) {
  const double ms = std::clamp(retention_s * 100.0, 1000.0, 3'600'000.0);
  return std::chrono::milliseconds(static_cast<int64_t>(ms));
}

std::string Days(double d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", d);
  return buf;
}

}  // namespace

RetentionSweep::RetentionSweep(StudyService* service, store::ReadPool* reads,
                               double retention_days, EventLog log)
    : service_(service),
      reads_(reads),
      retention_s_(retention_days * 86400.0),
      interval_(IntervalOf(retention_days * 86400.0)),
      log_(std::move(log)) {}

RetentionSweep::~RetentionSweep() { Stop(); }

void RetentionSweep::Start() {
  std::lock_guard<std::mutex> lock(mu_);
  stopping_ = false;
  if (!thread_.joinable()) thread_ = std::thread([this] { Loop(); });
}

void RetentionSweep::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    cv_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

int RetentionSweep::SweepOnce() {
  int purged = 0;
  int64_t last_id = -1;
  while (true) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stopping_) return purged;
    }
    const std::string cutoff = study::UtcSecondsAgo(retention_s_);
    std::vector<int64_t> ids;
    Status s = reads_->With([&](store::StudyStore& st) {
      return st.ExpiredStudies(cutoff, kBatch, &ids);
    });
    if (!s.ok()) {
      log_("retention sweep: " + s.ToString());
      return purged;
    }
    if (ids.empty() || ids.front() == last_id) return purged;
    for (int64_t id : ids) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (stopping_) return purged;
      }
      CancelResult result;
      s = service_->Cancel(id, /*purge=*/true, &result);
      if (!s.ok()) {
        log_("retention sweep: study " + std::to_string(id) + ": " +
             s.ToString());
        return purged;
      }
      ++purged;
      log_("retention: study " + std::to_string(id) +
           " purged (dismissed or failed before " + cutoff +
           ", past --retention-days " + Days(retention_s_ / 86400.0) + ")");
    }
    last_id = ids.front();
    if (static_cast<int>(ids.size()) < kBatch) return purged;
  }
}

void RetentionSweep::Loop() {
  while (true) {
    SweepOnce();
    std::unique_lock<std::mutex> lock(mu_);
    if (cv_.wait_for(lock, interval_, [&] { return stopping_; })) return;
  }
}

}  // namespace platoonlab::jobs
