// Quotas: what an owner keeps (studies not purged, their stored bytes), the
// admins' per-owner overrides (migrations/0006_stored_quotas.sql) and the
// studies the retention sweep may purge.
#include "store/study_store.h"

namespace platoonlab::store {
namespace {

std::optional<int64_t> OptInt(const Statement& st, int col) {
  if (st.IsNull(col)) return std::nullopt;
  return st.Int(col);
}

OwnerQuota ReadQuota(const Statement& st) {
  OwnerQuota q;
  q.owner = st.Text(0);
  q.max_studies = OptInt(st, 1);
  q.max_bytes = OptInt(st, 2);
  q.updated_at = st.Text(3);
  return q;
}

}  // namespace

Status StudyStore::StoredUseOf(const std::string& owner, StoredUse* out) {
  Status s;
  Statement* st = Cached(
      R"sql(SELECT COUNT(*), COALESCE(SUM(stored_bytes), 0) FROM studies
            WHERE owner = ?1 AND purged_at IS NULL)sql",
      &s);
  if (!st) return s;
  st->Bind(1, std::string_view(owner));
  *out = StoredUse();
  s = Drain(*st, [&](const Statement& row) {
    out->studies = row.Int(0);
    out->bytes = row.Int(1);
  });
  st->Reset();
  return s;
}

Status StudyStore::GetOwnerQuota(const std::string& owner,
                                 std::optional<OwnerQuota>* out) {
  Status s;
  Statement* st = Cached(
      R"sql(SELECT owner, max_stored_studies, max_stored_bytes, updated_at
            FROM owner_quotas WHERE owner = ?1)sql",
      &s);
  if (!st) return s;
  st->Bind(1, std::string_view(owner));
  out->reset();
  s = Drain(*st, [&](const Statement& row) { *out = ReadQuota(row); });
  st->Reset();
  return s;
}

Status StudyStore::ListOwnerQuotas(std::vector<OwnerQuota>* out) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(SELECT owner, max_stored_studies, max_stored_bytes, updated_at
            FROM owner_quotas ORDER BY owner)sql",
      &st);
  if (!s.ok()) return s;
  out->clear();
  return Drain(st,
               [&](const Statement& row) { out->push_back(ReadQuota(row)); });
}

Status StudyStore::SetOwnerQuota(const OwnerQuota& q) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(INSERT OR REPLACE INTO owner_quotas
              (owner, max_stored_studies, max_stored_bytes, updated_at)
            VALUES (?1, ?2, ?3, ?4))sql",
      &st);
  if (!s.ok()) return s;
  st.Bind(1, std::string_view(q.owner));
  if (q.max_studies)
    st.Bind(2, *q.max_studies);
  else
    st.BindNull(2);
  if (q.max_bytes)
    st.Bind(3, *q.max_bytes);
  else
    st.BindNull(3);
  st.Bind(4, std::string_view(q.updated_at));
  return st.Run();
}

Status StudyStore::ExpiredStudies(const std::string& cutoff, int limit,
                                  std::vector<int64_t>* out) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(SELECT id FROM studies
            WHERE status IN ('dismissed', 'failed') AND purged_at IS NULL
              AND COALESCE(finished_at, created_at) < ?1
            ORDER BY COALESCE(finished_at, created_at), id LIMIT ?2)sql",
      &st);
  if (!s.ok()) return s;
  st.Bind(1, std::string_view(cutoff)).Bind(2, int64_t{limit});
  out->clear();
  return Drain(st, [&](const Statement& row) { out->push_back(row.Int(0)); });
}

}  // namespace platoonlab::store
