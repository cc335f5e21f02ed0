// Idempotency keys: (owner, key) -> the study a request created and the hash
// of that request.
#include "store/study_store.h"

namespace platoonlab::store {

Status StudyStore::FindIdempotencyKey(
    const std::string& owner, const std::string& key,
    std::optional<std::pair<std::string, int64_t>>* out) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(SELECT request_hash, study_id FROM idempotency_keys
            WHERE owner = ?1 AND key = ?2)sql",
      &st);
  if (!s.ok()) return s;
  st.Bind(1, std::string_view(owner)).Bind(2, std::string_view(key));
  out->reset();
  return Drain(st, [&](const Statement& row) {
    *out = std::make_pair(row.Text(0), row.Int(1));
  });
}

Status StudyStore::InsertIdempotencyKey(const std::string& owner,
                                        const std::string& key,
                                        const std::string& request_hash,
                                        int64_t study_id,
                                        const std::string& now) {
  Status s;
  Statement* st = Cached(
      R"sql(INSERT INTO idempotency_keys (owner, key, request_hash, study_id,
                                          created_at)
            VALUES (?1, ?2, ?3, ?4, ?5))sql",
      &s);
  if (!st) return s;
  st->Bind(1, std::string_view(owner)).Bind(2, std::string_view(key));
  st->Bind(3, std::string_view(request_hash))
      .Bind(4, study_id)
      .Bind(5, std::string_view(now));
  return st->Run();
}

}  // namespace platoonlab::store
