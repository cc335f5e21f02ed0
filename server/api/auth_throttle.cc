#include "api/auth_throttle.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace platoonlab::api {

void AuthThrottle::Refill(Bucket& b, Clock::time_point now) {
  const double per_s = 1.0 / std::chrono::duration<double>(kRefill).count();
  b.left = std::min<double>(
      kBurst,
      b.left + std::chrono::duration<double>(now - b.at).count() * per_s);
  b.at = now;
}

bool AuthThrottle::Blocked(const std::string& address, const std::string& token,
                           int* retry_after_s) {
  std::lock_guard<std::mutex> lock(mu_);
  if (known_.count(std::hash<std::string>{}(token))) return false;
  auto it = buckets_.find(address);
  if (it == buckets_.end()) return false;
  Refill(it->second, Clock::now());
  if (it->second.left >= 1.0) return false;
  const double per_s = 1.0 / std::chrono::duration<double>(kRefill).count();
  *retry_after_s =
      std::max(1, static_cast<int>(std::ceil((1.0 - it->second.left) / per_s)));
  return true;
}

void AuthThrottle::Failed(const std::string& address) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto now = Clock::now();
  if (buckets_.size() >= kMaxAddresses && !buckets_.count(address)) {
    // Bounded: forget the addresses whose budget is whole again, or, when
    // every one is spent, all of them.
    for (auto it = buckets_.begin(); it != buckets_.end();) {
      Refill(it->second, now);
      it = it->second.left >= kBurst ? buckets_.erase(it) : std::next(it);
    }
    if (buckets_.size() >= kMaxAddresses) buckets_.clear();
  }
  auto [it, fresh] = buckets_.try_emplace(address);
  if (fresh) it->second.at = now;
  Refill(it->second, now);
  it->second.left = std::max(0.0, it->second.left - 1.0);
}

void AuthThrottle::Succeeded(const std::string& token) {
  std::lock_guard<std::mutex> lock(mu_);
  const size_t h = std::hash<std::string>{}(token);
  if (!known_.insert(h).second) return;
  known_order_.push_back(h);
  if (known_order_.size() > kMaxKnownTokens) {
    known_.erase(known_order_.front());
    known_order_.pop_front();
  }
}

}  // namespace platoonlab::api
