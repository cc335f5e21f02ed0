// The threads that recompute /trajectory iterations: a fixed number of
// workers and a bounded queue, so that the HTTP threads never simulate and at
// most workers + queue computations are admitted at once (the next request is
// answered 503 with Retry-After).
#ifndef PLATOONLAB_API_TRAJECTORY_POOL_H_
#define PLATOONLAB_API_TRAJECTORY_POOL_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

namespace platoonlab::api {

class TrajectoryPool {
 public:
  TrajectoryPool(int workers, int queue);
  ~TrajectoryPool();  // finishes the admitted work, then joins
  TrajectoryPool(const TrajectoryPool&) = delete;
  TrajectoryPool& operator=(const TrajectoryPool&) = delete;

  // Runs `work` on a worker; false (and nothing runs) when workers + queue
  // computations are already admitted.
  bool TrySubmit(std::function<void()> work);
  int capacity() const { return capacity_; }

 private:
  void Work();

  const int capacity_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;  // mu_
  int admitted_ = 0;                         // queued or running; mu_
  bool stopping_ = false;                    // mu_
  std::vector<std::thread> threads_;
};

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_TRAJECTORY_POOL_H_
