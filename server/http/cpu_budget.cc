#include "http/cpu_budget.h"

#include <algorithm>
#include <cstdio>

#include "study/clock.h"

namespace platoonlab::http {
namespace {

CpuBudget::Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<CpuBudget::Clock::duration>(
      std::chrono::duration<double>(s));
}

}  // namespace

CpuBudget::CpuBudget(double cores, Clock::duration burst,
                     std::function<bool()> contended,
                     std::function<void(const std::string&)> log)
    : cores_(cores),
      burst_(burst),
      contended_(std::move(contended)),
      log_(std::move(log)) {}

CpuBudget::Ticket CpuBudget::Admit() {
  Ticket t;
  if (cores_ <= 0.0 || !contended_ || !contended_()) return t;
  std::unique_lock<std::mutex> lock(mu_);
  if (stopped_) return t;
  const Clock::time_point now = Clock::now();
  const Clock::time_point start = std::max(paid_until_, now - burst_);
  t.charged = true;
  t.estimate = estimate_;
  paid_until_ = std::min(start + Seconds(estimate_ / cores_), now + kMaxWait);
  std::string line;
  if (start > now) {
    ++waited_;
    waited_seconds_ += std::chrono::duration<double>(start - now).count();
    if (log_ && now - last_log_ >= std::chrono::minutes(1)) {
      char text[256];
      std::snprintf(text, sizeof text,
                    "http: %lld requests waited %.1f s in all for their turn "
                    "(the request threads keep to %g cores while the "
                    "workers simulate: --request-cpu)",
                    static_cast<long long>(waited_ - logged_waited_),
                    waited_seconds_ - logged_waited_seconds_, cores_);
      line = text;
      logged_waited_ = waited_;
      logged_waited_seconds_ = waited_seconds_;
      last_log_ = now;
    }
    cv_.wait_until(lock, start, [&] { return stopped_; });
  }
  lock.unlock();
  if (!line.empty()) log_(line);
  t.cpu_start = study::ThreadCpuTime();
  return t;
}

void CpuBudget::Settle(const Ticket& t) {
  if (!t.charged) return;
  const double cost = std::max(
      0.0, std::chrono::duration<double>(study::ThreadCpuTime() - t.cpu_start)
               .count());
  std::lock_guard<std::mutex> lock(mu_);
  paid_until_ = std::min(paid_until_ + Seconds((cost - t.estimate) / cores_),
                         Clock::now() + kMaxWait);
  estimate_ += (cost - estimate_) / 16.0;
}

void CpuBudget::Stop() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = true;
  cv_.notify_all();
}

int64_t CpuBudget::waited() const {
  std::lock_guard<std::mutex> lock(mu_);
  return waited_;
}

double CpuBudget::waited_seconds() const {
  std::lock_guard<std::mutex> lock(mu_);
  return waited_seconds_;
}

}  // namespace platoonlab::http
