// Studies: their rows and their lifecycle (accepted -> running -> successful,
// failed or dismissed).
#include "store/study_store.h"

#include "store/store_sql.h"
#include "store/stored_bytes.h"

namespace platoonlab::store {
namespace {

using study::StudyRow;
using study::StudyStatus;

constexpr const char* kStudyColumns =
    R"sql(id, name, owner, status, seed, algorithms_json, mprs_json,
          iterations, config_json, iterations_done, iterations_total,
          created_at, started_at, finished_at, error, sweep_json)sql";

std::optional<std::string> OptText(const Statement& st, int col) {
  if (st.IsNull(col)) return std::nullopt;
  return st.Text(col);
}

StudyRow ReadStudy(const Statement& st) {
  StudyRow r;
  r.id = st.Int(0);
  r.name = st.Text(1);
  r.owner = st.Text(2);
  // An unknown word (a newer binary's) reads as failed rather than active.
  r.status = study::ParseStudyStatus(st.Text(3)).value_or(StudyStatus::kFailed);
  r.seed = st.Int(4);
  r.algorithms_json = st.Text(5);
  r.mprs_json = st.Text(6);
  r.iterations = st.Int(7);
  r.config_json = st.Text(8);
  r.iterations_done = st.Int(9);
  r.iterations_total = st.Int(10);
  r.created_at = st.Text(11);
  r.started_at = OptText(st, 12);
  r.finished_at = OptText(st, 13);
  r.error = OptText(st, 14);
  r.sweep_json = st.Text(15);
  return r;
}

}  // namespace

Statement* StudyStore::Cached(const char* sql, Status* status) {
  auto it = cache_.find(sql);
  if (it != cache_.end()) return it->second.get();
  auto st = std::make_unique<Statement>();
  *status = db_.Prepare(sql, st.get());
  if (!status->ok()) return nullptr;
  return (cache_[sql] = std::move(st)).get();
}

Status StudyStore::GetStudy(int64_t id, std::optional<StudyRow>* out) {
  // Prepared once per connection: every poll of a study reads its row, and
  // preparing took most of that read.
  static const std::string sql =
      std::string("SELECT ") + kStudyColumns + " FROM studies WHERE id = ?1";
  Status s;
  Statement* st = Cached(sql.c_str(), &s);
  if (!st) return s;
  st->Bind(1, id);
  out->reset();
  s = Drain(*st, [&](const Statement& row) { *out = ReadStudy(row); });
  st->Reset();
  return s;
}

Status StudyStore::ListStudies(const StudyFilter& f,
                               std::vector<StudyRow>* out) {
  std::string sql =
      std::string("SELECT ") + kStudyColumns + " FROM studies WHERE 1";
  if (f.status) sql += " AND status = ?1";
  if (!f.owner.empty()) sql += " AND owner = ?2";
  if (f.before_id > 0) sql += " AND id < ?3";
  sql += " ORDER BY id DESC LIMIT ?4";
  Statement st;
  Status s = db_.Prepare(sql, &st);
  if (!s.ok()) return s;
  if (f.status) st.Bind(1, std::string_view(study::Name(*f.status)));
  if (!f.owner.empty()) st.Bind(2, std::string_view(f.owner));
  if (f.before_id > 0) st.Bind(3, f.before_id);
  st.Bind(4, int64_t{f.limit});
  out->clear();
  return Drain(st,
               [&](const Statement& row) { out->push_back(ReadStudy(row)); });
}

Status StudyStore::ActiveStudies(std::vector<StudyRow>* out) {
  Statement st;
  Status s = db_.Prepare(std::string("SELECT ") + kStudyColumns +
                             " FROM studies WHERE status IN " ACTIVE_STATUSES
                             " ORDER BY id",
                         &st);
  if (!s.ok()) return s;
  out->clear();
  return Drain(st,
               [&](const Statement& row) { out->push_back(ReadStudy(row)); });
}

Status StudyStore::CountActive(const std::string& owner, int64_t* out) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(SELECT COUNT(*) FROM studies
            WHERE owner = ?1 AND status IN )sql" ACTIVE_STATUSES,
      &st);
  if (!s.ok()) return s;
  st.Bind(1, std::string_view(owner));
  *out = 0;
  return Drain(st, [&](const Statement& row) { *out = row.Int(0); });
}

Status StudyStore::CountByStatus(std::map<StudyStatus, int64_t>* out) {
  Statement st;
  Status s =
      db_.Prepare("SELECT status, COUNT(*) FROM studies GROUP BY status", &st);
  if (!s.ok()) return s;
  out->clear();
  return Drain(st, [&](const Statement& row) {
    if (auto status = study::ParseStudyStatus(row.Text(0)))
      (*out)[*status] = row.Int(1);
  });
}

Status StudyStore::InsertStudy(const StudyRow& r, int64_t* id) {
  Status s;
  Statement* st = Cached(
      R"sql(INSERT INTO studies (name, owner, status, seed, algorithms_json,
                                 mprs_json, iterations, config_json,
                                 iterations_done, iterations_total, created_at,
                                 stored_bytes, sweep_json)
            VALUES (?1, ?2, 'accepted', ?3, ?4, ?5, ?6, ?7, 0, ?8, ?9, ?10,
                    ?11))sql",
      &s);
  if (!st) return s;
  st->Bind(1, std::string_view(r.name))
      .Bind(2, std::string_view(r.owner))
      .Bind(3, r.seed);
  st->Bind(4, std::string_view(r.algorithms_json))
      .Bind(5, std::string_view(r.mprs_json));
  st->Bind(6, r.iterations).Bind(7, std::string_view(r.config_json));
  st->Bind(8, r.iterations_total).Bind(9, std::string_view(r.created_at));
  st->Bind(10, StudyRowBytes(r)).Bind(11, std::string_view(r.sweep_json));
  s = st->Run();
  if (!s.ok()) return s;
  *id = db_.LastInsertId();
  return Status::Ok();
}

Status StudyStore::MarkRunning(int64_t study_id, const std::string& now,
                               bool* changed) {
  Status s;
  Statement* st = Cached(
      R"sql(UPDATE studies SET status = 'running',
                                 started_at = COALESCE(started_at, ?2)
            WHERE id = ?1 AND status = 'accepted')sql",
      &s);
  if (!st) return s;
  st->Bind(1, study_id).Bind(2, std::string_view(now));
  s = st->Run();
  *changed = s.ok() && db_.Changes() > 0;
  return s;
}

Status StudyStore::Dismiss(int64_t study_id, const std::string& now,
                           bool* changed) {
  Status s;
  Statement* st = Cached(
      R"sql(UPDATE studies SET status = 'dismissed', finished_at = ?2
            WHERE id = ?1 AND status IN )sql" ACTIVE_STATUSES,
      &s);
  if (!st) return s;
  st->Bind(1, study_id).Bind(2, std::string_view(now));
  s = st->Run();
  *changed = s.ok() && db_.Changes() > 0;
  return s;
}

Status StudyStore::MarkFailed(int64_t study_id, const std::string& error,
                              const std::string& now, bool* changed) {
  Status s;
  Statement* st = Cached(
      R"sql(UPDATE studies SET status = 'failed', error = ?2, finished_at = ?3
            WHERE id = ?1 AND status IN )sql" ACTIVE_STATUSES,
      &s);
  if (!st) return s;
  st->Bind(1, study_id)
      .Bind(2, std::string_view(error))
      .Bind(3, std::string_view(now));
  s = st->Run();
  if (changed) *changed = s.ok() && db_.Changes() > 0;
  return s;
}

}  // namespace platoonlab::store
