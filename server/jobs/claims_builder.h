// Checks the paper's claims on every successful study once (study/claims.h)
// and stores the document (store: the claims table), so that GET /claims
// reads one row and never scans records. One thread: a study is read in one
// scan of its iterations and crashes (StudyStore::ReadClaimsInput), evaluated,
// and its document written through the one writer. Studies that finished
// while no builder ran (a crash between the last chunk and the claims, or a
// database from before the claims table) are found and built at Start().
#ifndef PLATOONLAB_JOBS_CLAIMS_BUILDER_H_
#define PLATOONLAB_JOBS_CLAIMS_BUILDER_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "store/writer.h"

namespace platoonlab::jobs {

using simcore::Status;

class ClaimsBuilder {
 public:
  ClaimsBuilder(store::Writer* writer, store::ReadPool* reads,
                std::function<void(const std::string&)> log);
  ~ClaimsBuilder();  // Stop()
  ClaimsBuilder(const ClaimsBuilder&) = delete;
  ClaimsBuilder& operator=(const ClaimsBuilder&) = delete;

  // Queues every successful study that has no claims yet, then starts the
  // thread.
  Status Start();
  // Queues a study that has just become successful (any thread).
  void Add(int64_t study_id);
  // Stops: a scan under way is cut short (within 4096 rows), an evaluation
  // finishes; what is left is built at the next Start(). Idempotent.
  void Stop();

  // Reads, evaluates and stores the claims of one study (the thread's step);
  // nothing when it is not successful or already has its claims.
  Status Build(int64_t study_id);

 private:
  void Loop();

  store::Writer* writer_;
  store::ReadPool* reads_;
  std::function<void(const std::string&)> log_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<int64_t> queue_;           // guarded by mu_
  bool stopping_ = false;               // mu_
  std::atomic<bool> stop_read_{false};  // Stop() cuts a long scan short
  std::thread thread_;
};

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_CLAIMS_BUILDER_H_
