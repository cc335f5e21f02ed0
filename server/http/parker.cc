#include "http/parker.h"

#include <pthread.h>
#include <sys/epoll.h>
#include <unistd.h>

#include <cerrno>
#include <utility>
#include <vector>

namespace platoonlab::http {

ConnectionParker::ConnectionParker(int max_idle,
                                   std::chrono::milliseconds idle_timeout)
    : max_idle_(max_idle < 1 ? 1 : max_idle),
      idle_timeout_(idle_timeout),
      epoll_fd_(::epoll_create1(EPOLL_CLOEXEC)) {
  thread_ = std::thread([this] { Run(); });
}

ConnectionParker::~ConnectionParker() {
  Stop();
  if (epoll_fd_ >= 0) ::close(epoll_fd_);
}

ConnectionParker::OnWake ConnectionParker::Take(uint64_t id) {
  auto it = parked_.find(id);
  if (it == parked_.end()) return nullptr;  // woken already
  OnWake fn = std::move(it->second.on_wake);
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, it->second.fd, nullptr);
  order_.erase(it->second.in_order);
  parked_.erase(it);
  return fn;
}

void ConnectionParker::Park(int fd, OnWake on_wake) {
  OnWake evicted;
  Wake refused = Wake::kStopping;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!stopped_ && epoll_fd_ >= 0) {
      if (static_cast<int>(parked_.size()) >= max_idle_ && !order_.empty())
        evicted = Take(order_.front());
      const uint64_t id = next_id_++;
      epoll_event ev{};
      ev.events = EPOLLIN | EPOLLRDHUP;
      ev.data.u64 = id;
      if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) == 0) {
        order_.push_back(id);
        parked_.emplace(id, Entry{fd, Clock::now(), std::move(on_wake),
                                  std::prev(order_.end())});
        on_wake = nullptr;
      } else {
        refused = Wake::kEvicted;  // no room in the kernel's set
      }
    }
  }
  if (evicted) evicted(Wake::kEvicted);
  if (on_wake) on_wake(refused);
}

void ConnectionParker::Run() {
  pthread_setname_np(pthread_self(), "pl-parker");
  constexpr int kBatch = 64;
  epoll_event events[kBatch];
  std::vector<std::pair<OnWake, Wake>> woken;
  while (!stopping_.load()) {
    const int n =
        epoll_fd_ < 0 ? 0 : ::epoll_wait(epoll_fd_, events, kBatch, 50);
    if (n < 0 && errno != EINTR) break;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (int i = 0; i < n; ++i) {
        if (OnWake fn = Take(events[i].data.u64))
          woken.emplace_back(std::move(fn), Wake::kReadable);
      }
      const auto now = Clock::now();
      while (!order_.empty()) {
        auto it = parked_.find(order_.front());
        if (now - it->second.since < idle_timeout_) break;
        woken.emplace_back(Take(order_.front()), Wake::kIdle);
      }
    }
    for (auto& [fn, why] : woken) fn(why);
    woken.clear();
  }
}

void ConnectionParker::Stop() {
  std::vector<OnWake> left;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_) return;
    stopped_ = true;
    stopping_ = true;
  }
  if (thread_.joinable()) thread_.join();
  {
    std::lock_guard<std::mutex> lock(mu_);
    while (!order_.empty()) left.push_back(Take(order_.front()));
  }
  for (OnWake& fn : left) fn(Wake::kStopping);
}

int ConnectionParker::parked() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(parked_.size());
}

}  // namespace platoonlab::http
