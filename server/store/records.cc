// Records: the work ledger (chunks), iteration and crash rows written with it,
// and read back in key order.
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "simcore/record_schema.h"
#include "store/store_sql.h"
#include "store/stored_bytes.h"
#include "store/study_store.h"

namespace platoonlab::store {
namespace {

using simcore::IterationRecord;

simcore::VehicleType ParseType(const std::string& name) {
  if (name == "ICV") return simcore::VehicleType::kICV;
  if (name == "leader") return simcore::VehicleType::kLeader;
  return simcore::VehicleType::kHV;
}

// The columns of a record come from its field table (simcore/record_schema.h):
// the column is the field's name, INTEGER, REAL (NULL for "none") or TEXT by
// its kind.

// "p.name1, p.name2, ..." of a field table.
template <typename Fields>
std::string ColumnList(const Fields& fields, std::string_view prefix = "") {
  std::string out;
  simcore::ForEachField(fields, [&](const auto& f) {
    if (!out.empty()) out += ", ";
    out.append(prefix).append(f.name);
  });
  return out;
}

template <typename Field, typename Record>
void ReadField(const Statement& st, int col, const Field& f, Record* r) {
  using T = typename Field::ValueType;
  T& v = r->*f.member;
  if constexpr (std::is_same_v<T, int>) {
    v = static_cast<int>(st.Int(col));
  } else if constexpr (std::is_same_v<T, int64_t>) {
    v = st.Int(col);
  } else if constexpr (std::is_same_v<T, double>) {
    if (st.IsNull(col) && f.kind == simcore::FieldKind::kRealOrNone) {
      v = std::numeric_limits<double>::infinity();
    } else if (st.IsNull(col) && f.kind == simcore::FieldKind::kRealOrNull) {
      v = simcore::kNotRecorded;  // a row stored before the column existed
    } else {
      v = st.Real(col);
    }
  } else if constexpr (std::is_same_v<T, std::string>) {
    v = st.Text(col);
  } else {
    static_assert(std::is_same_v<T, simcore::VehicleType>);
    v = ParseType(st.Text(col));
  }
}

template <typename Field, typename Record>
void BindField(Statement& st, int i, const Field& f, const Record& r) {
  using T = typename Field::ValueType;
  const T& v = r.*f.member;
  if constexpr (std::is_same_v<T, int>) {
    st.Bind(i, int64_t{v});
  } else if constexpr (std::is_same_v<T, int64_t>) {
    st.Bind(i, v);
  } else if constexpr (std::is_same_v<T, double>) {
    if (f.kind == simcore::FieldKind::kRealOrNone ||
        f.kind == simcore::FieldKind::kRealOrNull) {
      st.Bind(i, std::isfinite(v) ? std::optional<double>(v) : std::nullopt);
    } else {
      st.Bind(i, v);
    }
  } else if constexpr (std::is_same_v<T, std::string>) {
    st.BindStatic(i, std::string_view(v));
  } else {
    static_assert(std::is_same_v<T, simcore::VehicleType>);
    st.BindStatic(i, std::string_view(simcore::VehicleTypeName(v)));
  }
}

// Reads columns c, c + 1, ... into the table's fields.
template <typename Fields, typename Record>
void ReadFields(const Statement& st, int c, const Fields& fields, Record* r) {
  simcore::ForEachField(fields,
                        [&](const auto& f) { ReadField(st, c++, f, r); });
}

// Binds parameters i, i + 1, ... to the table's fields (texts without a copy:
// the record outlives the statement's run).
template <typename Fields, typename Record>
void BindFields(Statement& st, int i, const Fields& fields, const Record& r) {
  simcore::ForEachField(fields,
                        [&](const auto& f) { BindField(st, i++, f, r); });
}

// The iteration and the record's fields, after the key columns the caller
// selects.
void ReadRecord(const Statement& st, int c, IterationRecord* r) {
  r->iteration = static_cast<uint64_t>(st.Int(c));
  ReadFields(st, c + 1, simcore::IterationFields(), r);
}

const std::string& RecordColumns() {
  static const std::string kColumns =
      "iteration, " + ColumnList(simcore::IterationFields());
  return kColumns;
}

void ReadCrash(const Statement& st, int c, simcore::CrashRecord* r) {
  ReadFields(st, c, simcore::CrashFields(), r);
}

const std::string& CrashColumns() {
  static const std::string kColumns = ColumnList(simcore::CrashFields());
  return kColumns;
}

constexpr int kIterationKeys =
    5;                         // study_id, algorithm, mpr_index, iteration, mpr
constexpr int kCrashKeys = 4;  // study_id, algorithm, mpr_index, iteration

// Rows per INSERT statement: a chunk's rows go in statements of kInsertRows
// rows (one bind pass, one VDBE run, one statement end each), the rest one
// row at a time, so that SQLite's per-statement cost is paid once per
// kInsertRows rows.
constexpr int kInsertRows = 32;

constexpr int kIterationColumns =
    kIterationKeys +
    static_cast<int>(
        simcore::FieldCount<decltype(simcore::IterationFields())>());
constexpr int kCrashColumns =
    kCrashKeys +
    static_cast<int>(simcore::FieldCount<decltype(simcore::CrashFields())>());

// "(?, ?, ...), (?, ...)": `rows` rows of `columns` parameters, numbered in
// order (row r's column j is parameter r * columns + j + 1).
std::string ValueRows(int rows, int columns) {
  std::string out;
  for (int r = 0; r < rows; ++r) {
    out += r ? ", (" : "(";
    for (int j = 0; j < columns; ++j) out += j ? ", ?" : "?";
    out += ')';
  }
  return out;
}

// INSERT OR REPLACE of `rows` iteration rows.
std::string InsertIterationSql(int rows) {
  return "INSERT OR REPLACE INTO iterations (study_id, algorithm, mpr_index, "
         "iteration, mpr, " +
         ColumnList(simcore::IterationFields()) + ") VALUES " +
         ValueRows(rows, kIterationColumns);
}

std::string InsertCrashSql(int rows) {
  return "INSERT OR REPLACE INTO crashes (study_id, algorithm, mpr_index, "
         "iteration, " +
         ColumnList(simcore::CrashFields()) + ") VALUES " +
         ValueRows(rows, kCrashColumns);
}

// The texts of the statements (static: the statement cache keys them by
// address).
const std::string& InsertIterationsSql() {
  static const std::string kSql = InsertIterationSql(kInsertRows);
  return kSql;
}
const std::string& InsertIterationSql() {
  static const std::string kSql = InsertIterationSql(1);
  return kSql;
}
const std::string& InsertCrashesSql() {
  static const std::string kSql = InsertCrashSql(kInsertRows);
  return kSql;
}
const std::string& InsertCrashSql() {
  static const std::string kSql = InsertCrashSql(1);
  return kSql;
}

// Restricts to the filter's point and to keys after its cursor.
std::string RecordWhere(const RecordFilter& f, bool with_car) {
  std::string w = " WHERE study_id = ?1";
  if (f.algorithm) w += " AND algorithm = ?2";
  if (f.mpr_index) w += " AND mpr_index = ?3";
  if (!f.mpr_indices.empty()) {
    w += " AND mpr_index IN (";
    for (size_t i = 0; i < f.mpr_indices.size(); ++i) {
      if (i) w += ',';
      w += std::to_string(f.mpr_indices[i]);
    }
    w += ")";
  }
  if (!f.after_algorithm.empty()) {
    w += with_car
             ? " AND (algorithm, mpr_index, iteration, car) > (?4, ?5, ?6, ?7)"
             : " AND (algorithm, mpr_index, iteration) > (?4, ?5, ?6)";
  }
  return w;
}

void BindRecordFilter(Statement& st, int64_t study_id, const RecordFilter& f,
                      bool with_car) {
  st.Bind(1, study_id);
  if (f.algorithm) st.Bind(2, std::string_view(*f.algorithm));
  if (f.mpr_index) st.Bind(3, int64_t{*f.mpr_index});
  if (!f.after_algorithm.empty()) {
    st.Bind(4, std::string_view(f.after_algorithm))
        .Bind(5, int64_t{f.after_mpr_index});
    st.Bind(6, f.after_iteration);
    if (with_car) st.Bind(7, int64_t{f.after_car});
  }
  st.Bind(8, int64_t{f.limit});
}

}  // namespace

Status StudyStore::Ledger(int64_t study_id, std::vector<LedgerEntry>* out) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(SELECT point_index, first_iteration, count FROM chunks
            WHERE study_id = ?1 ORDER BY point_index, first_iteration)sql",
      &st);
  if (!s.ok()) return s;
  st.Bind(1, study_id);
  out->clear();
  return Drain(st, [&](const Statement& row) {
    out->push_back({static_cast<int>(row.Int(0)), row.Int(1), row.Int(2)});
  });
}

Status StudyStore::ForEachRecord(
    int64_t study_id, const std::string& algorithm, int mpr_index, int64_t from,
    const std::function<bool(const IterationRecord&)>& fn) {
  Statement it, cr;
  Status s = db_.Prepare("SELECT " + RecordColumns() +
                             R"sql( FROM iterations
                 WHERE study_id = ?1 AND algorithm = ?2 AND mpr_index = ?3
                   AND iteration >= ?4
                 ORDER BY iteration)sql",
                         &it);
  if (!s.ok()) return s;
  s = db_.Prepare("SELECT iteration, " + CrashColumns() +
                      R"sql( FROM crashes
                             WHERE study_id = ?1 AND algorithm = ?2
                               AND mpr_index = ?3 AND iteration >= ?4
                             ORDER BY iteration, time_s, car)sql",
                  &cr);
  if (!s.ok()) return s;
  for (Statement* st : {&it, &cr}) {
    st->Bind(1, study_id)
        .Bind(2, std::string_view(algorithm))
        .Bind(3, int64_t{mpr_index});
    st->Bind(4, from);
  }
  // Merge the two ordered streams: crashes belong to the iteration of equal
  // index.
  bool have_crash = cr.Step();
  IterationRecord r;
  while (it.Step()) {
    ReadRecord(it, 0, &r);
    r.crash_records.clear();
    while (have_crash && cr.Int(0) < static_cast<int64_t>(r.iteration))
      have_crash = cr.Step();
    while (have_crash && cr.Int(0) == static_cast<int64_t>(r.iteration)) {
      r.crash_records.emplace_back();
      ReadCrash(cr, 1, &r.crash_records.back());
      have_crash = cr.Step();
    }
    if (!fn(r)) break;
  }
  if (!it.status().ok()) return it.status();
  return cr.status();
}

Status StudyStore::ListIterations(int64_t study_id, const RecordFilter& f,
                                  std::vector<IterationRow>* out) {
  Statement st;
  Status s =
      db_.Prepare("SELECT algorithm, mpr_index, mpr, " + RecordColumns() +
                      " FROM iterations" + RecordWhere(f, false) +
                      " ORDER BY algorithm, mpr_index, iteration LIMIT ?8",
                  &st);
  if (!s.ok()) return s;
  BindRecordFilter(st, study_id, f, false);
  out->clear();
  return Drain(st, [&](const Statement& row) {
    IterationRow r;
    r.algorithm = row.Text(0);
    r.mpr_index = static_cast<int>(row.Int(1));
    r.mpr = row.Real(2);
    ReadRecord(row, 3, &r.record);
    out->push_back(std::move(r));
  });
}

Status StudyStore::ListCrashes(int64_t study_id, const RecordFilter& f,
                               std::vector<CrashRow>* out) {
  Statement st;
  Status s = db_.Prepare(
      "SELECT c.algorithm, c.mpr_index, i.mpr, c.iteration, " +
          ColumnList(simcore::CrashFields(), "c.") +
          " FROM (SELECT * FROM crashes" + RecordWhere(f, true) +
          R"sql( ORDER BY algorithm, mpr_index, iteration, car LIMIT ?8) c
                 JOIN iterations i
                   USING (study_id, algorithm, mpr_index, iteration)
                 ORDER BY c.algorithm, c.mpr_index, c.iteration, c.car)sql",
      &st);
  if (!s.ok()) return s;
  BindRecordFilter(st, study_id, f, true);
  out->clear();
  return Drain(st, [&](const Statement& row) {
    CrashRow r;
    r.algorithm = row.Text(0);
    r.mpr_index = static_cast<int>(row.Int(1));
    r.mpr = row.Real(2);
    r.iteration = row.Int(3);
    ReadCrash(row, 4, &r.crash);
    out->push_back(std::move(r));
  });
}

Status StudyStore::CommitChunk(const ChunkWrite& c, const std::string& now,
                               ChunkOutcome* out) {
  return CommitChunk(c, c.records, now, out);
}

Status StudyStore::CommitChunk(const ChunkWrite& c,
                               std::span<const IterationRecord> records,
                               const std::string& now, ChunkOutcome* out) {
  *out = ChunkOutcome();
  Status s;
  // The ledger row first: only an active study takes records, and a chunk that
  // is already in the ledger (a re-run) changes nothing.
  Statement* ledger = Cached(
      R"sql(INSERT OR IGNORE INTO chunks (study_id, point_index,
                                           first_iteration, count, committed_at)
            SELECT ?1, ?2, ?3, ?4, ?5 FROM studies
            WHERE id = ?1 AND status IN )sql" ACTIVE_STATUSES,
      &s);
  if (!ledger) return s;
  const int64_t count = static_cast<int64_t>(records.size());
  ledger->Bind(1, c.study_id).Bind(2, int64_t{c.point_index}).Bind(3, c.first);
  ledger->Bind(4, count).Bind(5, std::string_view(now));
  s = ledger->Run();
  if (!s.ok()) return s;
  if (db_.Changes() == 0) return Status::Ok();

  const std::string_view alg = simcore::AlgorithmName(c.algorithm);
  int64_t bytes = ChunkRowBytes(now);
  // Iteration rows in statements of kInsertRows rows; crash rows (of any
  // iterations) likewise, the rest of each one row at a time. Every text is
  // bound without a copy (it outlives the statement's run).
  Statement* ins_many = Cached(InsertIterationsSql().c_str(), &s);
  if (!ins_many) return s;
  Statement* ins_one = Cached(InsertIterationSql().c_str(), &s);
  if (!ins_one) return s;
  Statement* crash_many = Cached(InsertCrashesSql().c_str(), &s);
  if (!crash_many) return s;
  Statement* crash_one = Cached(InsertCrashSql().c_str(), &s);
  if (!crash_one) return s;
  auto bind_iteration = [&](Statement& q, int base, const IterationRecord& r) {
    q.Bind(base + 1, c.study_id)
        .BindStatic(base + 2, alg)
        .Bind(base + 3, int64_t{c.mpr_index})
        .Bind(base + 4, static_cast<int64_t>(r.iteration))
        .Bind(base + 5, c.mpr);
    BindFields(q, base + kIterationKeys + 1, simcore::IterationFields(), r);
  };
  struct PendingCrash {
    const simcore::CrashRecord* crash;
    int64_t iteration;
  };
  PendingCrash crashes[kInsertRows];
  int n_crashes = 0;
  auto bind_crash = [&](Statement& q, int base, const PendingCrash& k) {
    q.Bind(base + 1, c.study_id)
        .BindStatic(base + 2, alg)
        .Bind(base + 3, int64_t{c.mpr_index})
        .Bind(base + 4, k.iteration);
    BindFields(q, base + kCrashKeys + 1, simcore::CrashFields(), *k.crash);
  };
  const size_t n_records = records.size();
  size_t i = 0;
  while (i < n_records) {
    const bool many = i + kInsertRows <= n_records;
    const size_t rows = many ? kInsertRows : 1;
    Statement& q = many ? *ins_many : *ins_one;
    for (size_t r = 0; r < rows; ++r) {
      const IterationRecord& rec = records[i + r];
      bytes += IterationRowBytes(alg, rec);
      bind_iteration(q, static_cast<int>(r) * kIterationColumns, rec);
    }
    s = q.Run();
    if (!s.ok()) return s;
    // The crash rows of these iterations (after them: the foreign key).
    for (size_t r = 0; r < rows; ++r) {
      const IterationRecord& rec = records[i + r];
      for (const simcore::CrashRecord& k : rec.crash_records) {
        bytes += CrashRowBytes(alg, simcore::VehicleTypeName(k.striker_type),
                               simcore::VehicleTypeName(k.struck_type));
        crashes[n_crashes++] = {&k, static_cast<int64_t>(rec.iteration)};
        if (n_crashes == kInsertRows) {
          for (int j = 0; j < kInsertRows; ++j)
            bind_crash(*crash_many, j * kCrashColumns, crashes[j]);
          s = crash_many->Run();
          if (!s.ok()) return s;
          n_crashes = 0;
        }
      }
    }
    i += rows;
  }
  for (int j = 0; j < n_crashes; ++j) {
    bind_crash(*crash_one, 0, crashes[j]);
    s = crash_one->Run();
    if (!s.ok()) return s;
  }
  Statement* progress = Cached(
      R"sql(UPDATE studies SET
              iterations_done = iterations_done + ?2,
              status = CASE WHEN iterations_done + ?2 >= iterations_total
                            THEN 'successful' ELSE 'running' END,
              started_at = COALESCE(started_at, ?3),
              finished_at = CASE WHEN iterations_done + ?2 >= iterations_total
                                 THEN ?3 ELSE finished_at END,
              stored_bytes = stored_bytes + ?4
            WHERE id = ?1
            RETURNING iterations_done, status)sql",
      &s);
  if (!progress) return s;
  progress->Bind(1, c.study_id).Bind(2, count).Bind(3, std::string_view(now));
  progress->Bind(4, bytes);
  bool row = progress->Step();
  if (row) {
    out->iterations_done = progress->Int(0);
    out->completed = study::ParseStudyStatus(progress->Text(1)) ==
                     study::StudyStatus::kSuccessful;
  }
  while (progress->Step()) {
  }
  s = progress->status();
  progress->Reset();
  if (!s.ok()) return s;
  // The chunk's attempt (if its executor recorded one) has ended.
  Statement* attempt = Cached(
      R"sql(DELETE FROM chunk_attempts
            WHERE study_id = ?1 AND point_index = ?2 AND first_iteration = ?3)sql",
      &s);
  if (!attempt) return s;
  attempt->Bind(1, c.study_id).Bind(2, int64_t{c.point_index}).Bind(3, c.first);
  s = attempt->Run();
  if (!s.ok()) return s;
  out->written = true;
  return Status::Ok();
}

Status StudyStore::PurgeRecords(int64_t study_id) {
  Status s;
  for (const char* sql : {"DELETE FROM claims WHERE study_id = ?1",
                          "DELETE FROM chunk_attempts WHERE study_id = ?1",
                          "DELETE FROM crashes WHERE study_id = ?1",
                          "DELETE FROM iterations WHERE study_id = ?1",
                          "DELETE FROM chunks WHERE study_id = ?1",
                          R"sql(UPDATE studies SET
                iterations_done = 0, status = 'dismissed', stored_bytes = 0,
                finished_at = COALESCE(finished_at,
                                       strftime('%Y-%m-%dT%H:%M:%SZ', 'now')),
                purged_at = COALESCE(purged_at,
                                     strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
              WHERE id = ?1)sql"}) {
    Statement* st = Cached(sql, &s);
    if (!st) return s;
    st->Bind(1, study_id);
    s = st->Run();
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace platoonlab::store
