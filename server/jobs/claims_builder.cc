#include "jobs/claims_builder.h"

#include <chrono>

#include "study/claims.h"
#include "study/claims_marker.h"
#include "study/clock.h"
#include "study/study_plan.h"

namespace platoonlab::jobs {

using study::Json;

ClaimsBuilder::ClaimsBuilder(store::Writer* writer, store::ReadPool* reads,
                             std::function<void(const std::string&)> log)
    : writer_(writer), reads_(reads), log_(std::move(log)) {}

ClaimsBuilder::~ClaimsBuilder() { Stop(); }

Status ClaimsBuilder::Start() {
  std::vector<int64_t> missing;
  Status s = reads_->With(
      [&](store::StudyStore& st) { return st.StudiesWithoutClaims(&missing); });
  if (!s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  queue_.insert(queue_.end(), missing.begin(), missing.end());
  stopping_ = false;
  stop_read_ = false;
  if (!thread_.joinable()) thread_ = std::thread([this] { Loop(); });
  return Status::Ok();
}

void ClaimsBuilder::Add(int64_t study_id) {
  std::lock_guard<std::mutex> lock(mu_);
  queue_.push_back(study_id);
  cv_.notify_one();
}

void ClaimsBuilder::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    stop_read_ = true;
    cv_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

void ClaimsBuilder::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    const int64_t id = queue_.front();
    queue_.pop_front();
    lock.unlock();
    const Status s = Build(id);
    // Not retried here: the study stays without claims (GET /claims answers
    // 503) and the next start tries again.
    if (s.code() == Status::Code::kCancelled) {
      log_("claims of study " + std::to_string(id) +
           " left for the next start (stopping)");
    } else if (!s.ok()) {
      log_("claims of study " + std::to_string(id) +
           " failed: " + s.ToString());
    }
    lock.lock();
  }
}

Status ClaimsBuilder::Build(int64_t study_id) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<study::StudyRow> row;
  study::StudyPlan plan;
  study::ClaimsInput input;
  bool wanted = false;
  Status s = reads_->With([&](store::StudyStore& st) {
    Status r = st.GetStudy(study_id, &row);
    if (!r.ok() || !row || row->status != study::StudyStatus::kSuccessful)
      return r;
    std::optional<std::string> stored;
    r = st.GetClaims(study_id, &stored);
    if (!r.ok() || stored) return r;
    r = study::PlanFromRow(*row, &plan);
    if (!r.ok()) return r;
    wanted = true;
    return st.ReadClaimsInput(plan, &input, &stop_read_);
  });
  if (!s.ok() || !wanted) return s;
  size_t iterations = 0;
  for (const study::PointRecords& p : input.points)
    iterations += p.iterations.size();
  const auto read = std::chrono::steady_clock::now();
  Json doc = study::EvaluateClaims(input);
  const auto evaluated = std::chrono::steady_clock::now();
  input = study::ClaimsInput();  // the records are not needed any more
  // A study that is not the paper's design has a document that depends on its
  // points alone (every claim not_covered): a marker of a few bytes is stored
  // and the same document is built on read.
  bool not_covered = true;
  for (const Json& c : doc["claims"])
    not_covered = not_covered && c.value("verdict", "") == "not_covered";
  not_covered = not_covered && doc == study::PointsOnlyClaims(plan);
  const std::string text = not_covered ? study::kClaimsNotCovered
                                       : study::ClaimsDocumentText(doc, *row);
  bool stored = false;
  s = writer_->Run([&](store::StudyStore& st) {
    return st.PutClaims(study_id, text, study::NowUtc(), &stored);
  });
  if (!s.ok()) return s;
  if (!stored) {
    // A purge (or anything that made the study not successful) came first.
    log_("claims of study " + std::to_string(study_id) +
         " checked but not stored: the study is no longer successful "
         "(purged)");
    return Status::Ok();
  }
  auto ms = [](auto from, auto to) {
    return std::to_string(
        std::chrono::duration_cast<std::chrono::milliseconds>(to - from)
            .count());
  };
  log_("claims of study " + std::to_string(study_id) + " checked (" +
       std::to_string(iterations) + " iterations: read in " + ms(start, read) +
       " ms, evaluated in " + ms(read, evaluated) + " ms, stored in " +
       ms(evaluated, std::chrono::steady_clock::now()) + " ms" +
       (not_covered ? ", every claim not_covered" : "") + ")");
  return Status::Ok();
}

}  // namespace platoonlab::jobs
