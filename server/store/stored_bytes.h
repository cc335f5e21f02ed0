// How the bytes a study keeps are counted (docs/api.md, "Quotas"): at each
// write, from what was written - 8 bytes a number, a text's length, one byte
// a column - for the study's row, each iteration, crash and ledger row of a
// chunk, and its claims row. Cheap (no page accounting) and honest within
// SQLite's own overhead (b-tree pages, indexes); migrations/0006 counts the
// rows of older studies the same way.
#ifndef PLATOONLAB_STORE_STORED_BYTES_H_
#define PLATOONLAB_STORE_STORED_BYTES_H_

#include <cstdint>
#include <string_view>

#include "simcore/types.h"
#include "study/study_row.h"

namespace platoonlab::store {

inline int64_t TextBytes(std::string_view s) {
  return static_cast<int64_t>(s.size());
}

// A new study's row (15 columns, 7 of them numbers or NULL at insert).
inline int64_t StudyRowBytes(const study::StudyRow& r) {
  return 15 + 8 * 7 + TextBytes(r.name) + TextBytes(r.owner) +
         TextBytes("accepted") + TextBytes(r.algorithms_json) +
         TextBytes(r.mprs_json) + TextBytes(r.config_json) +
         TextBytes(r.created_at) + TextBytes(r.sweep_json);
}

// One iterations row (20 columns, 18 numbers; 16 and 14 before
// migrations/0007).
inline int64_t IterationRowBytes(std::string_view algorithm,
                                 const simcore::IterationRecord& r) {
  return 20 + 8 * 18 + TextBytes(algorithm) + TextBytes(r.layout);
}

// One crashes row (13 columns, 10 numbers; 10 and 7 before migrations/0007).
inline int64_t CrashRowBytes(std::string_view algorithm,
                             std::string_view striker,
                             std::string_view struck) {
  return 13 + 8 * 10 + TextBytes(algorithm) + TextBytes(striker) +
         TextBytes(struck);
}

// One chunks (ledger) row (5 columns, 4 numbers).
inline int64_t ChunkRowBytes(std::string_view committed_at) {
  return 5 + 8 * 4 + TextBytes(committed_at);
}

// One claims row (3 columns, 1 number).
inline int64_t ClaimsRowBytes(std::string_view document,
                              std::string_view computed_at) {
  return 3 + 8 + TextBytes(document) + TextBytes(computed_at);
}

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_STORED_BYTES_H_
