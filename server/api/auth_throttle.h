// Failed authentication, per client address: a burst of wrong tokens is
// answered 401, then the address's further unknown tokens get 429 with
// Retry-After without being looked up, until its budget refills (a token
// bucket: `burst` failures, one more every `refill`). A token that has
// authenticated before is never held back, so valid clients behind the same
// address (a NAT, the proxy's client) are not slowed.
#ifndef PLATOONLAB_API_AUTH_THROTTLE_H_
#define PLATOONLAB_API_AUTH_THROTTLE_H_

#include <chrono>
#include <cstddef>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <unordered_set>

namespace platoonlab::api {

class AuthThrottle {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr int kBurst = 20;                  // [-] failures before 429
  static constexpr std::chrono::seconds kRefill{2};  // [s] per failure

  // True when `token` from `address` is to be answered 429 without a look-up;
  // `retry_after_s` receives the wait.
  bool Blocked(const std::string& address, const std::string& token,
               int* retry_after_s);
  void Failed(const std::string& address);
  void Succeeded(const std::string& token);

 private:
  struct Bucket {
    double left = kBurst;
    Clock::time_point at;
  };
  // Refills `b` up to now.
  static void Refill(Bucket& b, Clock::time_point now);

  static constexpr size_t kMaxAddresses = 1 << 16;
  static constexpr size_t kMaxKnownTokens = 4096;
  std::mutex mu_;
  std::map<std::string, Bucket> buckets_;  // mu_; no full buckets kept long
  std::unordered_set<size_t> known_;       // mu_; hashes of good tokens
  std::deque<size_t> known_order_;         // mu_; oldest first
};

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_AUTH_THROTTLE_H_
