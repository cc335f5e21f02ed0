#include "jobs/spool_io.h"

#include <exception>

namespace platoonlab::jobs {

using Clock = std::chrono::steady_clock;

namespace {

Status Stalled() {
  return Status::Busy("spool",
                      "spool stalled (a call into the spool's file system "
                      "did not return in time)");
}

}  // namespace

SpoolIo::SpoolIo(std::chrono::milliseconds deadline)
    : deadline_(deadline), state_(std::make_shared<State>()) {
  thread_ = std::thread(&SpoolIo::Serve, state_);
}

SpoolIo::~SpoolIo() {
  Stop();
  std::unique_lock<std::mutex> lock(state_->mu);
  // A call stuck in the kernel keeps its thread; the state outlives us.
  const bool stuck = state_->running != nullptr;
  lock.unlock();
  if (stuck)
    thread_.detach();
  else
    thread_.join();
}

void SpoolIo::Serve(std::shared_ptr<State> st) {
  std::unique_lock<std::mutex> lock(st->mu);
  while (true) {
    st->cv.wait(lock, [&] { return st->stop || !st->queue.empty(); });
    if (st->stop) break;
    std::shared_ptr<Job> job = std::move(st->queue.front());
    st->queue.pop_front();
    st->running = job;
    st->started = Clock::now();
    lock.unlock();
    Status s;
    try {
      s = job->fn();
    } catch (const std::exception& e) {
      s = Status::IoError("spool", e.what());
    }
    lock.lock();
    job->status = std::move(s);
    job->done = true;
    st->running = nullptr;
    st->cv.notify_all();
  }
  st->exited = true;
  st->cv.notify_all();
}

bool SpoolIo::StalledLocked() const {
  return state_->running != nullptr &&
         Clock::now() - state_->started > deadline_;
}

bool SpoolIo::stalled() const {
  std::lock_guard<std::mutex> lock(state_->mu);
  return StalledLocked();
}

Status SpoolIo::RunJob(std::function<Status()> fn, bool* done) {
  auto job = std::make_shared<Job>();
  job->fn = std::move(fn);
  std::unique_lock<std::mutex> lock(state_->mu);
  if (state_->stop) return Status::Cancelled("spool", "stopping");
  if (StalledLocked()) return Stalled();
  state_->queue.push_back(job);
  state_->cv.notify_all();
  const auto until = Clock::now() + deadline_;
  while (!job->done && !state_->stop) {
    if (state_->cv.wait_until(lock, until) == std::cv_status::timeout) break;
  }
  if (job->done) {
    if (done) *done = true;
    return job->status;
  }
  // Not run yet: it will not be (its caller is gone).
  std::erase(state_->queue, job);
  if (state_->stop) return Status::Cancelled("spool", "stopping");
  return Stalled();
}

void SpoolIo::Post(std::function<Status()> fn) {
  auto job = std::make_shared<Job>();
  job->fn = std::move(fn);
  std::lock_guard<std::mutex> lock(state_->mu);
  if (state_->stop || StalledLocked()) return;
  state_->queue.push_back(std::move(job));
  state_->cv.notify_all();
}

void SpoolIo::Stop() {
  std::lock_guard<std::mutex> lock(state_->mu);
  state_->stop = true;
  state_->queue.clear();
  state_->cv.notify_all();
}

}  // namespace platoonlab::jobs
