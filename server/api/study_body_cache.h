// The JSON text of GET /api/v1/studies/{id} for the rows served last. A poll
// of a running study reads its row, which changes once per committed chunk;
// when the row equals the one a cached text was built from, that text is the
// answer (building and serializing the study's resolved config took most of
// a poll: 220 k of its 320 k instructions).
#ifndef PLATOONLAB_API_STUDY_BODY_CACHE_H_
#define PLATOONLAB_API_STUDY_BODY_CACHE_H_

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <unordered_map>

#include "study/study_row.h"

namespace platoonlab::api {

class StudyBodyCache {
 public:
  explicit StudyBodyCache(size_t capacity) : capacity_(capacity) {}
  StudyBodyCache(const StudyBodyCache&) = delete;
  StudyBodyCache& operator=(const StudyBodyCache&) = delete;

  // The text for `row`: the cached one when it was built from an equal row,
  // else `build()`'s, which is kept (the least recently used goes when full).
  std::string Get(const study::StudyRow& row,
                  const std::function<std::string()>& build) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      auto it = entries_.find(row.id);
      if (it != entries_.end() && it->second.row == row) {
        it->second.used = ++clock_;
        return it->second.body;
      }
    }
    std::string body = build();
    std::lock_guard<std::mutex> lock(mu_);
    if (entries_.size() >= capacity_ && entries_.count(row.id) == 0) {
      auto oldest = entries_.begin();
      for (auto it = entries_.begin(); it != entries_.end(); ++it) {
        if (it->second.used < oldest->second.used) oldest = it;
      }
      entries_.erase(oldest);
    }
    entries_[row.id] = Entry{row, body, ++clock_};
    return body;
  }

 private:
  struct Entry {
    study::StudyRow row;
    std::string body;
    uint64_t used = 0;
  };
  const size_t capacity_;
  std::mutex mu_;
  std::unordered_map<int64_t, Entry> entries_;  // mu_
  uint64_t clock_ = 0;                          // mu_
};

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_STUDY_BODY_CACHE_H_
