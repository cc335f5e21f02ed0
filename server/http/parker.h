// Idle connections parked outside the worker pool: a connection waiting for
// its next request (keep-alive, or a fresh one whose first bytes have not come)
// costs a file descriptor in one epoll set, not a thread. When its bytes
// arrive, the parker hands it back (Wake::kReadable) and a worker serves it;
// one idle longer than `idle_timeout` is closed (kIdle); with `max_idle`
// connections parked, a new one closes the longest-idle (kEvicted). Stop()
// gives every parked connection kStopping.
#ifndef PLATOONLAB_HTTP_PARKER_H_
#define PLATOONLAB_HTTP_PARKER_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <thread>

namespace platoonlab::http {

class ConnectionParker {
 public:
  enum class Wake { kReadable, kIdle, kEvicted, kStopping };
  // Called once per Park, on the parker's thread (or the caller's when the
  // parker is full or stopped): it must not block.
  using OnWake = std::function<void(Wake)>;

  ConnectionParker(int max_idle, std::chrono::milliseconds idle_timeout);
  ~ConnectionParker();  // Stop()
  ConnectionParker(const ConnectionParker&) = delete;
  ConnectionParker& operator=(const ConnectionParker&) = delete;

  // Watches `fd` until a byte (or the end of the stream) can be read.
  void Park(int fd, OnWake on_wake);
  // Wakes every parked connection with kStopping and ends the thread; a Park
  // after it wakes at once with kStopping.
  void Stop();
  int parked() const;
  int max_idle() const { return max_idle_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Entry {
    int fd;
    Clock::time_point since;
    OnWake on_wake;
    std::list<uint64_t>::iterator in_order;
  };
  void Run();
  // Takes `id` out of the set (and the epoll set); guarded by mu_.
  OnWake Take(uint64_t id);

  const int max_idle_;
  const std::chrono::milliseconds idle_timeout_;
  const int epoll_fd_;
  mutable std::mutex mu_;
  std::map<uint64_t, Entry> parked_;  // guarded by mu_
  std::list<uint64_t> order_;         // guarded by mu_; longest idle first
  uint64_t next_id_ = 1;              // guarded by mu_
  bool stopped_ = false;              // guarded by mu_
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_PARKER_H_
