// The one record schema (simcore/record_schema.h): the migrated SQLite tables
// have exactly its columns, in its order and of its kinds (a row added without
// a migration fails here); every field of a record survives the Slurm spool's
// codec bit for bit; the API's JSON and CSV name its fields in its order.
#include "simcore/record_schema.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "api/record_codec.h"
#include "jobs/spool.h"
#include "store/migrations.h"
#include "store/sqlite.h"
#include "store/study_store.h"
#include "study/clock.h"
#include "study/study_row.h"
#include "study/study_spec.h"

namespace platoonlab {
namespace {

using simcore::CrashRecord;
using simcore::FieldKind;
using simcore::IterationRecord;

template <typename Fields>
std::vector<std::string> Names(const Fields& fields) {
  std::vector<std::string> names;
  simcore::ForEachField(fields,
                        [&](const auto& f) { names.push_back(f.name); });
  return names;
}

template <typename Fields>
std::vector<std::string> SqlTypes(const Fields& fields) {
  std::vector<std::string> types;
  simcore::ForEachField(fields, [&](const auto& f) {
    switch (f.kind) {
      case FieldKind::kInt:
      case FieldKind::kInt64:
        types.push_back("INTEGER");
        break;
      case FieldKind::kReal:
      case FieldKind::kRealOrNone:
      case FieldKind::kRealOrNull:
        types.push_back("REAL");
        break;
      case FieldKind::kText:
      case FieldKind::kVehicleType:
        types.push_back("TEXT");
        break;
    }
  });
  return types;
}

// The columns of a migrated table after its `keys` key columns.
void TableColumns(store::Connection& db, const std::string& table, size_t keys,
                  std::vector<std::string>* names,
                  std::vector<std::string>* types) {
  store::Statement st;
  ASSERT_TRUE(db.Prepare("PRAGMA table_info(" + table + ")", &st).ok());
  size_t i = 0;
  while (st.Step()) {
    if (i++ < keys) continue;
    names->push_back(st.Text(1));
    types->push_back(st.Text(2));
  }
}

TEST(RecordSchemaTest, MigratedTablesHaveTheSchemasColumns) {
  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("record_schema_" + std::to_string(getpid()) + ".sqlite"))
          .string();
  std::filesystem::remove(path);
  {
    store::Connection db;
    ASSERT_TRUE(store::Connection::Open(path, /*create=*/true, &db).ok());
    ASSERT_TRUE(store::Migrate(db).ok());
    std::vector<std::string> names, types;
    // study_id, algorithm, mpr_index, iteration, mpr.
    TableColumns(db, "iterations", 5, &names, &types);
    EXPECT_EQ(names, Names(simcore::IterationFields()));
    EXPECT_EQ(types, SqlTypes(simcore::IterationFields()));
    names.clear();
    types.clear();
    // study_id, algorithm, mpr_index, iteration.
    TableColumns(db, "crashes", 4, &names, &types);
    EXPECT_EQ(names, Names(simcore::CrashFields()));
    EXPECT_EQ(types, SqlTypes(simcore::CrashFields()));
  }
  std::filesystem::remove(path);
}

// Distinct values in every field (doubles with all their bits used).
template <typename Fields, typename Record>
void Fill(const Fields& fields, int salt, Record* r) {
  int i = salt;
  simcore::ForEachField(fields, [&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::ValueType;
    ++i;
    if constexpr (std::is_same_v<T, std::string>) {
      r->*f.member = std::string(static_cast<size_t>(i), 'H');
    } else if constexpr (std::is_same_v<T, simcore::VehicleType>) {
      r->*f.member = static_cast<simcore::VehicleType>(i % 3);
    } else if constexpr (std::is_same_v<T, double>) {
      r->*f.member = 1.0 / (i + 0.3);
    } else if constexpr (std::is_same_v<T, int64_t>) {
      r->*f.member = (int64_t{1} << 40) + i;
    } else {
      r->*f.member = 1000 + i;
    }
  });
}

template <typename Fields, typename Record>
void ExpectSameFields(const Fields& fields, const Record& a, const Record& b) {
  simcore::ForEachField(fields, [&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::ValueType;
    if constexpr (std::is_same_v<T, double>) {
      uint64_t x, y;
      std::memcpy(&x, &(a.*f.member), sizeof x);
      std::memcpy(&y, &(b.*f.member), sizeof y);
      EXPECT_EQ(x, y) << f.name;
    } else {
      EXPECT_TRUE(a.*f.member == b.*f.member) << f.name;
    }
  });
}

TEST(RecordSchemaTest, EveryFieldRoundTripsThroughTheSpool) {
  std::vector<IterationRecord> records(2);
  for (int k = 0; k < 2; ++k) {
    records[k].iteration = 10 + k;
    Fill(simcore::IterationFields(), 10 * k, &records[k]);
    records[k].crash_records.resize(k + 1);
    for (CrashRecord& c : records[k].crash_records)
      Fill(simcore::CrashFields(), 7 * k, &c);
  }
  const std::string bytes = jobs::spool::EncodeResult(3, 1, 10, records);
  std::vector<IterationRecord> back;
  ASSERT_TRUE(jobs::spool::DecodeResult(bytes, 3, 1, 10, 2, &back).ok());
  ASSERT_EQ(back.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(back[k].iteration, records[k].iteration);
    ExpectSameFields(simcore::IterationFields(), records[k], back[k]);
    ASSERT_EQ(back[k].crash_records.size(), records[k].crash_records.size());
    for (size_t c = 0; c < back[k].crash_records.size(); ++c) {
      ExpectSameFields(simcore::CrashFields(), records[k].crash_records[c],
                       back[k].crash_records[c]);
    }
  }
}

// Every field written by CommitChunk reads back bit for bit through the
// store's three readers (ForEachRecord, ListIterations, ListCrashes).
TEST(RecordSchemaTest, EveryFieldRoundTripsThroughTheStore) {
  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("record_store_" + std::to_string(getpid()) + ".sqlite"))
          .string();
  std::filesystem::remove(path);
  {
    store::Connection conn;
    ASSERT_TRUE(store::Connection::Open(path, /*create=*/true, &conn).ok());
    ASSERT_TRUE(store::Migrate(conn).ok());
    store::StudyStore db(std::move(conn));
    study::StudySpec spec;
    spec.algorithms = {simcore::Algorithm::kSD};
    spec.mprs = {0.5};
    spec.iterations = 2;
    spec.seed = 1;
    int64_t id = 0;
    ASSERT_TRUE(
        db.InsertStudy(study::NewStudyRow(spec, "t", study::NowUtc()), &id)
            .ok());
    bool changed = false;
    ASSERT_TRUE(db.MarkRunning(id, study::NowUtc(), &changed).ok());
    store::ChunkWrite w;
    w.study_id = id;
    w.algorithm = simcore::Algorithm::kSD;
    w.mpr = 0.5;
    w.records.resize(2);
    for (int k = 0; k < 2; ++k) {
      IterationRecord& r = w.records[k];
      r.iteration = k;
      Fill(simcore::IterationFields(), 10 * k, &r);
      r.crash_records.resize(1);
      Fill(simcore::CrashFields(), 7 * k, &r.crash_records[0]);
      r.crash_records[0].car = 2 + k;
    }
    w.records[1].min_ttc_s = simcore::kNoTtc;  // "none": NULL and back
    store::ChunkOutcome outcome;
    ASSERT_TRUE(db.CommitChunk(w, study::NowUtc(), &outcome).ok());
    ASSERT_TRUE(outcome.written);

    std::vector<IterationRecord> back;
    ASSERT_TRUE(db.ForEachRecord(id, "SD", 0, 0, [&](const IterationRecord& r) {
                    back.push_back(r);
                    return true;
                  }).ok());
    ASSERT_EQ(back.size(), 2u);
    std::vector<store::IterationRow> rows;
    ASSERT_TRUE(db.ListIterations(id, store::RecordFilter(), &rows).ok());
    ASSERT_EQ(rows.size(), 2u);
    std::vector<store::CrashRow> crashes;
    ASSERT_TRUE(db.ListCrashes(id, store::RecordFilter(), &crashes).ok());
    ASSERT_EQ(crashes.size(), 2u);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(back[k].iteration, w.records[k].iteration);
      ExpectSameFields(simcore::IterationFields(), w.records[k], back[k]);
      ExpectSameFields(simcore::IterationFields(), w.records[k],
                       rows[k].record);
      ASSERT_EQ(back[k].crash_records.size(), 1u);
      ExpectSameFields(simcore::CrashFields(), w.records[k].crash_records[0],
                       back[k].crash_records[0]);
      EXPECT_EQ(crashes[k].iteration, k);
      ExpectSameFields(simcore::CrashFields(), w.records[k].crash_records[0],
                       crashes[k].crash);
    }
  }
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
}

TEST(RecordSchemaTest, TheApiCodecNamesTheSchemasFields) {
  std::vector<std::string> names;
  for (const auto& c : api::IterationColumns()) names.push_back(c.name);
  std::vector<std::string> expected = {"algorithm", "mpr", "mpr_index",
                                       "iteration"};
  for (const std::string& n : Names(simcore::IterationFields()))
    expected.push_back(n);
  EXPECT_EQ(names, expected);
  names.clear();
  for (const auto& c : api::CrashRecordColumns()) names.push_back(c.name);
  EXPECT_EQ(names, Names(simcore::CrashFields()));
  // The value of min_ttc_s's "none" is null in JSON.
  store::IterationRow row;
  row.record.min_ttc_s = simcore::kNoTtc;
  EXPECT_TRUE(api::RowJson<store::IterationRow>(
                  row, api::IterationColumns())["min_ttc_s"]
                  .is_null());
}

TEST(RecordSchemaTest, ResetGivesEveryFieldItsResetValue) {
  IterationRecord r;
  Fill(simcore::IterationFields(), 0, &r);
  simcore::ResetIterationFields(&r);
  EXPECT_EQ(r.crashes, 0);
  EXPECT_EQ(r.layout, "");
  EXPECT_EQ(r.min_ttc_s, simcore::kNoTtc);
  EXPECT_EQ(r.solver_evaluations, 0);
}

}  // namespace
}  // namespace platoonlab
