// Claims: the platoonlab.claims/1 document of a successful study, stored once
// (migrations/0004_claims.sql) and read back as text.
#include "store/study_store.h"

namespace platoonlab::store {

Status StudyStore::GetClaims(int64_t study_id,
                             std::optional<std::string>* document) {
  Statement st;
  Status s =
      db_.Prepare("SELECT document FROM claims WHERE study_id = ?1", &st);
  if (!s.ok()) return s;
  st.Bind(1, study_id);
  document->reset();
  return Drain(st, [&](const Statement& row) { *document = row.Text(0); });
}

Status StudyStore::StudiesWithoutClaims(std::vector<int64_t>* out) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(SELECT id FROM studies
            WHERE status = 'successful'
              AND NOT EXISTS (SELECT 1 FROM claims WHERE study_id = id)
            ORDER BY id)sql",
      &st);
  if (!s.ok()) return s;
  out->clear();
  return Drain(st, [&](const Statement& row) { out->push_back(row.Int(0)); });
}

Status StudyStore::PutClaims(int64_t study_id, const std::string& document,
                             const std::string& now) {
  Status s;
  Statement* st = Cached(
      R"sql(INSERT OR REPLACE INTO claims (study_id, document, computed_at)
            VALUES (?1, ?2, ?3))sql",
      &s);
  if (!st) return s;
  st->Bind(1, study_id)
      .Bind(2, std::string_view(document))
      .Bind(3, std::string_view(now));
  return st->Run();
}

}  // namespace platoonlab::store
