// The summary document of a study, aggregated from its stored records in
// (algorithm, MPR, iteration) order - byte-identical to `platoonlab run --json`
// once the study is successful. Cached per study and keyed by its progress, so
// polling does not re-aggregate: a running study's partial summary is brought
// up to date in the background at most once per kPartialRefresh (or per 5
// times the CPU time its last incremental rebuild took, whichever is longer,
// so that refreshing takes at most about a fifth of a core) while requests get
// the previous one at once. A cold build (the first, reading every stored
// record) does not set the pace: what a refresh costs is what it adds since the
// last one. A finished study's summary is completed once, by the first request
// for it. Each schema (summary/1, summary/2) has its document, built when first
// asked for, from the study's one aggregation.
//
// The aggregation is incremental: each point's running aggregate takes its
// records in iteration order. A committed chunk (Committed) that continues a
// point is added from memory as it is, without reading it back (one that
// comes while a build holds the aggregation waits in memory for that build,
// and one that comes early, a gap before it, waits for its gap, up to a
// bound); past that bound a chunk is not kept: the next build reads it from
// the store (once its gap is filled).
// The first build of a study (and any after a restart or an eviction) reads
// every stored record.
#ifndef PLATOONLAB_API_SUMMARY_CACHE_H_
#define PLATOONLAB_API_SUMMARY_CACHE_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "api/summary_json.h"
#include "simcore/stats.h"
#include "store/study_store.h"
#include "store/writer.h"
#include "study/study_row.h"
#include "study/study_status.h"

namespace platoonlab::api {

using simcore::Status;

inline constexpr auto kPartialRefresh = std::chrono::milliseconds(1000);
// [bytes] documents and running aggregations kept, least recently used
// evicted first (an evicted study's next request rebuilds it).
inline constexpr int64_t kSummaryCacheBytes = 128ll << 20;

struct SummaryDoc {
  std::string body;
  std::string etag;  // quoted, strong: a hash of the body
  int64_t iterations_done = 0;
  study::StudyStatus status = study::StudyStatus::kAccepted;
};

// A strong ETag ("\"<16 hex digits>\"") of `body` (64-bit FNV-1a).
std::string BodyEtag(const std::string& body);

class SummaryCache {
 public:
  // `partial_refresh`: how often a running study's summary is rebuilt at
  // most (kPartialRefresh; tests take 0).
  explicit SummaryCache(
      store::ReadPool* reads, int64_t capacity_bytes = kSummaryCacheBytes,
      std::chrono::steady_clock::duration partial_refresh = kPartialRefresh);
  ~SummaryCache();
  SummaryCache(const SummaryCache&) = delete;
  SummaryCache& operator=(const SummaryCache&) = delete;

  // The document for `study` (as just read) in `schema` (1 or 2,
  // api/summary_json.h); builds it when stale.
  Status Get(const study::StudyRow& study,
             std::shared_ptr<const SummaryDoc>* out, int schema = 1);
  void Forget(int64_t study_id);
  // A chunk just committed (jobs::StudyService::OnChunkCommitted, on the
  // writer's thread): extends its point's aggregate when it is the next in
  // order; never waits for a build (the build then reads it back).
  void Committed(std::shared_ptr<const store::ChunkWrite> chunk);
  int64_t capacity_bytes() const { return capacity_bytes_; }
  // How long `study`'s partial summary in `schema` waits now between
  // background rebuilds: max(partial_refresh, 5 x the last incremental
  // rebuild's CPU time); partial_refresh until one has been timed.
  std::chrono::steady_clock::duration RefreshDelay(int64_t study_id,
                                                   int schema) const;
  // What the kept entries hold now [bytes], and how many were evicted.
  int64_t bytes() const;
  int64_t evictions() const;

 private:
  // A study's points aggregated so far: each point has taken its records
  // 0..next-1, in order, so a refresh reads only what was committed since.
  struct Aggregation;
  // One schema's document of a study.
  struct Doc {
    std::shared_ptr<const SummaryDoc> doc;
    std::chrono::steady_clock::time_point built;
    // The CPU time the last incremental build took (a cold one, reading
    // every stored record, is not what a refresh costs: it leaves this as it
    // was).
    std::chrono::steady_clock::duration refresh_time{};
    bool building = false;
  };
  struct Entry {
    std::shared_ptr<Aggregation> aggregation;
    Doc docs[2];            // summary/1, summary/2
    int64_t bytes = 0;      // the document and the aggregation, estimated
    uint64_t last_use = 0;  // of use_clock_
  };
  // Drops least recently used entries (not `keep`, none being built) until
  // the kept bytes are within capacity_bytes_. Needs mu_.
  void EvictLocked(int64_t keep);
  std::chrono::steady_clock::duration RefreshDelayLocked(const Doc& d) const;
  // `cold`: whether it read every stored record (the aggregation's first
  // build, or one from scratch) rather than what was committed since.
  Status Build(const study::StudyRow& study, Aggregation* aggregation,
               int schema, std::shared_ptr<const SummaryDoc>* out, bool* cold);
  // Every stored record from the start (studies that stopped with gaps).
  Status BuildFromScratch(const study::StudyRow& study,
                          std::vector<simcore::SummaryPoint>* out,
                          std::vector<SweepValues>* sweep = nullptr);
  // Adds a committed chunk to `g` when it is the next of its point. Needs
  // g->mu.
  static void Extend(Aggregation* g,
                     const std::shared_ptr<const store::ChunkWrite>& chunk);
  // Adds `chunk`'s records to point `p` from its next iteration on.
  static void Take(Aggregation* g, size_t p, const store::ChunkWrite& chunk);
  // Forgets the early chunks whose records a build has read from the store.
  static void DropTaken(Aggregation* g);
  // Extends `g` by the chunks committed while a build held it. Needs g->mu.
  static void ExtendPending(Aggregation* g);
  // Builds and stores; clears the entry's `building`.
  Status Refresh(const study::StudyRow& study, int schema,
                 std::shared_ptr<const SummaryDoc>* out);
  void RefreshLoop();

  store::ReadPool* reads_;
  const int64_t capacity_bytes_;
  const std::chrono::steady_clock::duration partial_refresh_;
  mutable std::mutex mu_;
  uint64_t use_clock_ = 0;  // mu_
  int64_t evictions_ = 0;   // mu_
  std::condition_variable cv_;
  std::map<int64_t, Entry> entries_;  // guarded by mu_
  // background rebuilds (study, schema); mu_
  std::deque<std::pair<study::StudyRow, int>> wanted_;
  bool stopping_ = false;  // mu_
  std::thread refresher_;
};

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_SUMMARY_CACHE_H_
