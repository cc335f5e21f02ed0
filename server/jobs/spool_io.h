// Spool I/O with a deadline. The spool is a shared file system (NFS, Lustre,
// ...) that can stall: a call into it may not return for minutes. Every spool
// operation of the Slurm executor runs on this one helper thread, and the
// caller waits for it at most `deadline`; while a call is stuck past its
// deadline the spool counts as stalled (/healthz: "spool stalled"), further
// calls fail at once instead of queueing behind it, and Stop() returns
// without it (the stuck thread is left to the kernel; the process can still
// exit).
#ifndef PLATOONLAB_JOBS_SPOOL_IO_H_
#define PLATOONLAB_JOBS_SPOOL_IO_H_

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "simcore/status.h"

namespace platoonlab::jobs {

using simcore::Status;

class SpoolIo {
 public:
  explicit SpoolIo(std::chrono::milliseconds deadline);
  ~SpoolIo();
  SpoolIo(const SpoolIo&) = delete;
  SpoolIo& operator=(const SpoolIo&) = delete;

  // Runs `fn` on the helper thread and waits for it at most the deadline.
  // `fn` must own what it touches (the caller may be gone when it returns):
  // results come back through `out`, which Call fills only on completion.
  // Busy("spool", "spool stalled ...") when the deadline passed or an earlier
  // call is still stuck; Cancelled once stopping.
  template <class T>
  Status Call(std::function<Status(T*)> fn, T* out) {
    auto slot = std::make_shared<T>();
    bool done = false;
    Status s =
        RunJob([fn = std::move(fn), slot] { return fn(slot.get()); }, &done);
    if (done) *out = std::move(*slot);
    return s;
  }
  Status Run(std::function<Status()> fn) { return RunJob(std::move(fn)); }
  // Queues `fn` without waiting (clean-ups); dropped while stalled.
  void Post(std::function<Status()> fn);

  // True while a call has run longer than the deadline.
  bool stalled() const;
  // Wakes every waiting caller (Cancelled) and refuses new calls.
  void Stop();

 private:
  struct Job {
    std::function<Status()> fn;
    bool done = false;
    Status status;
  };
  struct State {
    std::mutex mu;
    std::condition_variable cv;
    std::deque<std::shared_ptr<Job>> queue;         // mu
    std::shared_ptr<Job> running;                   // mu
    std::chrono::steady_clock::time_point started;  // of `running`; mu
    bool stop = false;                              // mu
    bool exited = false;                            // the thread; mu
  };
  static void Serve(std::shared_ptr<State> state);
  // `done`: the call ran to its end (its outputs may be read).
  Status RunJob(std::function<Status()> fn, bool* done = nullptr);
  bool StalledLocked() const;

  const std::chrono::milliseconds deadline_;
  std::shared_ptr<State> state_;
  std::thread thread_;
};

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_SPOOL_IO_H_
