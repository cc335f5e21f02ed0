// The SQL of the study service, one StudyStore per connection (the writer
// thread owns the one that writes, handlers lease read-only ones). Its
// methods live by concern: studies and their lifecycle (study_store.cc), the
// work ledger and the records (records.cc), idempotency keys
// (idempotency_keys.cc). Rows come back as domain values (study::StudyRow).
#ifndef PLATOONLAB_STORE_STUDY_STORE_H_
#define PLATOONLAB_STORE_STUDY_STORE_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "simcore/types.h"
#include "store/sqlite.h"
#include "study/claims.h"
#include "study/study_plan.h"
#include "study/study_row.h"
#include "study/study_status.h"

namespace platoonlab::store {

struct StudyFilter {
  std::optional<study::StudyStatus> status;  // empty: any
  std::string owner;                         // empty: any
  int64_t before_id = 0;  // keyset cursor: only ids below this (0: no cursor)
  int limit = 20;
};

// A committed chunk: iterations [first, first + count) of point `point_index`.
struct LedgerEntry {
  int point_index = 0;
  int64_t first = 0;
  int64_t count = 0;
};

// The records of one chunk, to be committed together with its ledger row.
struct ChunkWrite {
  int64_t study_id = 0;
  int point_index = 0;
  simcore::Algorithm algorithm = simcore::Algorithm::kSD;
  int mpr_index = 0;
  double mpr = 0.0;
  int64_t first = 0;
  std::vector<simcore::IterationRecord>
      records;  // iterations first, first + 1, ...
};

// What committing a chunk did.
struct ChunkOutcome {
  bool written = false;  // false: the study is no longer active (chunk dropped)
  bool completed = false;  // this chunk was the study's last: now 'successful'
  int64_t iterations_done = 0;
};

// An iteration row as listed by /iterations (the record plus its point).
struct IterationRow {
  std::string algorithm;
  int mpr_index = 0;
  double mpr = 0.0;
  simcore::IterationRecord record;  // crash_records left empty
};

struct CrashRow {
  std::string algorithm;
  int mpr_index = 0;
  double mpr = 0.0;
  int64_t iteration = 0;
  simcore::CrashRecord crash;
};

// Filter and keyset cursor of /iterations and /crashes, in key order
// (algorithm, mpr_index, iteration[, car]).
struct RecordFilter {
  std::optional<std::string> algorithm;
  // A sweep study's filter naming several points (mpr_index IN (...));
  // empty: no such filter.
  std::vector<int> mpr_indices;
  std::optional<int> mpr_index;
  // Rows strictly after this key; empty algorithm: from the start.
  std::string after_algorithm;
  int after_mpr_index = 0;
  int64_t after_iteration = -1;
  int after_car = 0;
  int limit = 100;
};

// Attempts of one chunk (study, point, first iteration): started and not ended
// by a commit or on purpose. An executor records an attempt before the work
// (StartAttempt, committed), so that a process that dies in the middle of it
// leaves the count behind; a chunk with kMaxChunkAttempts such attempts is not
// run again: its study fails, naming the chunk.
inline constexpr int kMaxChunkAttempts = 3;

struct ChunkKey {
  int64_t study_id = 0;
  int point_index = 0;
  int64_t first = 0;
};

struct AttemptOutcome {
  int attempt = 0;       // the number of the attempt just recorded (1, 2, ...)
  bool gave_up = false;  // kMaxChunkAttempts were used: the study is now failed
};

// What an owner keeps (docs/api.md, "Quotas"): studies not purged and the
// bytes counted for them (stored_bytes, store/stored_bytes.h).
struct StoredUse {
  int64_t studies = 0;
  int64_t bytes = 0;
};

// An admin's override of the server's stored-data quotas for one owner
// (platoonlab quota set); an empty member keeps the server's own.
struct OwnerQuota {
  std::string owner;
  std::optional<int64_t> max_studies;
  std::optional<int64_t> max_bytes;
  std::string updated_at;
};

class StudyStore {
 public:
  explicit StudyStore(Connection db) : db_(std::move(db)) {}
  StudyStore(const StudyStore&) = delete;
  StudyStore& operator=(const StudyStore&) = delete;

  Connection& connection() { return db_; }

  // ---- reads
  Status GetStudy(int64_t id, std::optional<study::StudyRow>* out);
  Status ListStudies(const StudyFilter& filter,
                     std::vector<study::StudyRow>* out);
  Status ActiveStudies(
      std::vector<study::StudyRow>* out);  // accepted or running, oldest first
  Status CountActive(const std::string& owner, int64_t* out);
  Status CountByStatus(std::map<study::StudyStatus, int64_t>* out);
  Status Ledger(int64_t study_id, std::vector<LedgerEntry>* out);
  // The records of one point from iteration `from` on, in iteration order, with
  // their crash records, until `fn` returns false.
  Status ForEachRecord(
      int64_t study_id, const std::string& algorithm, int mpr_index,
      int64_t from,
      const std::function<bool(const simcore::IterationRecord&)>& fn);
  Status ListIterations(int64_t study_id, const RecordFilter& filter,
                        std::vector<IterationRow>* out);
  Status ListCrashes(int64_t study_id, const RecordFilter& filter,
                     std::vector<CrashRow>* out);
  // The stored claims document of a study (migrations/0004_claims.sql), empty
  // when none has been computed.
  Status GetClaims(int64_t study_id, std::optional<std::string>* document);
  // What the claims evaluator needs of every stored iteration of `plan`'s
  // points (crashes, energy loss, each crash's car and energy), in one scan
  // of the iterations and crashes tables. Memory: about 40 B per iteration
  // and 16 B per crash (a study at the default cap of 1e6 iterations with two
  // crashes each: ~80 MB; the paper's 44 000 iterations: ~3 MB). Corruption
  // when a point is not exactly iterations 0..plan.iterations-1; cancelled
  // soon after `*stop` turns true (a server shutting down).
  Status ReadClaimsInput(const study::StudyPlan& plan, study::ClaimsInput* out,
                         const std::atomic<bool>* stop = nullptr);
  // Successful studies with no claims document yet, oldest first.
  Status StudiesWithoutClaims(std::vector<int64_t>* out);
  // The study of (owner, key) and the hash of the request that created it.
  Status FindIdempotencyKey(
      const std::string& owner, const std::string& key,
      std::optional<std::pair<std::string, int64_t>>* out);
  // What `owner` keeps: studies not purged and their stored bytes.
  Status StoredUseOf(const std::string& owner, StoredUse* out);
  // The override of `owner`, empty when none was set.
  Status GetOwnerQuota(const std::string& owner,
                       std::optional<OwnerQuota>* out);
  Status ListOwnerQuotas(std::vector<OwnerQuota>* out);
  // Dismissed and failed studies, not purged, that finished (or, never
  // started, were created) before `cutoff` (RFC 3339, UTC), oldest first.
  Status ExpiredStudies(const std::string& cutoff, int limit,
                        std::vector<int64_t>* out);
  // The random id this database's server was given once
  // (server_identity.cc).
  Status ServerId(std::string* out);

  // ---- writes (the writer thread's store only; each inside its transaction)
  Status InsertStudy(const study::StudyRow& row, int64_t* id);
  Status InsertIdempotencyKey(const std::string& owner, const std::string& key,
                              const std::string& request_hash, int64_t study_id,
                              const std::string& now);
  Status CommitChunk(const ChunkWrite& chunk, const std::string& now,
                     ChunkOutcome* out);
  // The same with the records held elsewhere (`chunk.records` unused): no copy
  // of them.
  Status CommitChunk(const ChunkWrite& chunk,
                     std::span<const simcore::IterationRecord> records,
                     const std::string& now, ChunkOutcome* out);
  // accepted -> running (started_at = now); no-op otherwise.
  Status MarkRunning(int64_t study_id, const std::string& now, bool* changed);
  // accepted/running -> dismissed; `changed` false when already terminal.
  Status Dismiss(int64_t study_id, const std::string& now, bool* changed);
  // Stores (or replaces) the claims document of a study that is still
  // successful (a purge in the meantime wins: nothing is stored, `stored`
  // false). A study whose claims are all not_covered stores
  // study::kClaimsNotCovered instead of the document (built on read).
  Status PutClaims(int64_t study_id, const std::string& document,
                   const std::string& now, bool* stored);
  // Sets (or replaces) the override of `q.owner`.
  Status SetOwnerQuota(const OwnerQuota& q);
  // Deletes the records, the ledger and the claims of a study; its row stays,
  // dismissed and marked purged (it no longer counts in its owner's quota).
  Status PurgeRecords(int64_t study_id);
  // accepted/running -> failed; `changed` (optional) false when it was no
  // longer active (dismissed in the meantime).
  Status MarkFailed(int64_t study_id, const std::string& error,
                    const std::string& now, bool* changed = nullptr);
  // Records one more attempt of `chunk` (described as `what` in the error),
  // unless it already had kMaxChunkAttempts: then marks the study failed.
  Status StartAttempt(const ChunkKey& chunk, const std::string& what,
                      const std::string& now, AttemptOutcome* out);
  // Gives the attempt back: the chunk was abandoned on purpose (cancelled, a
  // clean shutdown), which does not count.
  Status ReleaseAttempt(const ChunkKey& chunk);
  // Attempts recorded for `chunk` and not ended (0 if none).
  Status Attempts(const ChunkKey& chunk, int* out);
  // Every chunk with attempts not ended, most attempts first: after a restart,
  // the chunks that were running when the process died.
  Status UnfinishedAttempts(std::vector<std::pair<ChunkKey, int>>* out);

 private:
  // One prepared statement per SQL text, reused.
  Statement* Cached(const char* sql, Status* status);

  Connection db_;
  std::unordered_map<const char*, std::unique_ptr<Statement>> cache_;
};

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_STUDY_STORE_H_
