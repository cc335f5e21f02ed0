#include "api/trajectory_pool.h"

#include <algorithm>

namespace platoonlab::api {

TrajectoryPool::TrajectoryPool(int workers, int queue)
    : capacity_(std::max(1, workers) + std::max(0, queue)) {
  for (int i = 0; i < std::max(1, workers); ++i)
    threads_.emplace_back([this] { Work(); });
}

TrajectoryPool::~TrajectoryPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

bool TrajectoryPool::TrySubmit(std::function<void()> work) {
  std::lock_guard<std::mutex> lock(mu_);
  if (stopping_ || admitted_ >= capacity_) return false;
  ++admitted_;
  queue_.push_back(std::move(work));
  cv_.notify_one();
  return true;
}

void TrajectoryPool::Work() {
  for (;;) {
    std::function<void()> work;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and drained
      work = std::move(queue_.front());
      queue_.pop_front();
    }
    work();
    std::lock_guard<std::mutex> lock(mu_);
    --admitted_;
  }
}

}  // namespace platoonlab::api
