// Attempts of chunks (migrations/0003_chunk_attempts.sql): the guard that keeps
// a chunk which kills the process from killing it again after every restart.
#include "store/store_sql.h"
#include "store/study_store.h"

namespace platoonlab::store {

Status StudyStore::StartAttempt(const ChunkKey& c, const std::string& what,
                                const std::string& now, AttemptOutcome* out) {
  *out = AttemptOutcome();
  int before = 0;
  Status s = Attempts(c, &before);
  if (!s.ok()) return s;
  if (before >= kMaxChunkAttempts) {
    out->attempt = before;
    out->gave_up = true;
    return MarkFailed(c.study_id,
                      what + " was started " + std::to_string(before) +
                          " times and the server stopped without finishing "
                          "it each time (killed or crashed); not run again",
                      now);
  }
  Statement* st = Cached(
      R"sql(INSERT INTO chunk_attempts (study_id, point_index, first_iteration,
                                         attempts, started_at)
            VALUES (?1, ?2, ?3, 1, ?4)
            ON CONFLICT (study_id, point_index, first_iteration)
            DO UPDATE SET attempts = attempts + 1, started_at = ?4)sql",
      &s);
  if (!st) return s;
  st->Bind(1, c.study_id).Bind(2, int64_t{c.point_index}).Bind(3, c.first);
  st->Bind(4, std::string_view(now));
  s = st->Run();
  if (s.ok()) out->attempt = before + 1;
  return s;
}

Status StudyStore::ReleaseAttempt(const ChunkKey& c) {
  Status s;
  // Decrement while more than one is left, else drop the row.
  Statement* dec = Cached(
      R"sql(UPDATE chunk_attempts SET attempts = attempts - 1
            WHERE study_id = ?1 AND point_index = ?2 AND first_iteration = ?3
              AND attempts > 1)sql",
      &s);
  if (!dec) return s;
  dec->Bind(1, c.study_id).Bind(2, int64_t{c.point_index}).Bind(3, c.first);
  s = dec->Run();
  if (!s.ok() || db_.Changes() > 0) return s;
  Statement* del = Cached(
      R"sql(DELETE FROM chunk_attempts
            WHERE study_id = ?1 AND point_index = ?2 AND first_iteration = ?3)sql",
      &s);
  if (!del) return s;
  del->Bind(1, c.study_id).Bind(2, int64_t{c.point_index}).Bind(3, c.first);
  return del->Run();
}

Status StudyStore::Attempts(const ChunkKey& c, int* out) {
  Status s;
  // Prepared once per connection: every chunk's start asks.
  Statement* st = Cached(
      R"sql(SELECT attempts FROM chunk_attempts
            WHERE study_id = ?1 AND point_index = ?2 AND first_iteration = ?3)sql",
      &s);
  if (!st) return s;
  st->Bind(1, c.study_id).Bind(2, int64_t{c.point_index}).Bind(3, c.first);
  *out = 0;
  s = Drain(*st,
            [&](const Statement& row) { *out = static_cast<int>(row.Int(0)); });
  st->Reset();
  return s;
}

Status StudyStore::UnfinishedAttempts(
    std::vector<std::pair<ChunkKey, int>>* out) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(SELECT a.study_id, a.point_index, a.first_iteration, a.attempts
            FROM chunk_attempts a JOIN studies s ON s.id = a.study_id
            WHERE s.status IN )sql" ACTIVE_STATUSES R"sql(
            ORDER BY a.attempts DESC, a.study_id, a.point_index,
                     a.first_iteration)sql",
      &st);
  if (!s.ok()) return s;
  out->clear();
  return Drain(st, [&](const Statement& row) {
    out->push_back(
        {ChunkKey{row.Int(0), static_cast<int>(row.Int(1)), row.Int(2)},
         static_cast<int>(row.Int(3))});
  });
}

}  // namespace platoonlab::store
