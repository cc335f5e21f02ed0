#include "store/migrations.h"

#include <cstdlib>

namespace platoonlab::store {
namespace {

int VersionOf(const Migration& m) {
  return std::atoi(m.name.substr(0, 4).c_str());
}

Status ReadUserVersion(Connection& db, int* version) {
  Statement st;
  Status s = db.Prepare("PRAGMA user_version", &st);
  if (!s.ok()) return s;
  *version = st.Step() ? static_cast<int>(st.Int(0)) : 0;
  return st.status();
}

}  // namespace

int SchemaVersion() {
  const auto& m = EmbeddedMigrations();
  return m.empty() ? 0 : VersionOf(m.back());
}

Status Migrate(Connection& db, const std::vector<Migration>& migrations) {
  Transaction tx(db);
  Status s = tx.Begin();
  if (!s.ok()) return s;
  int current = 0;
  s = ReadUserVersion(db, &current);
  if (!s.ok()) return s;
  const int newest = migrations.empty() ? 0 : VersionOf(migrations.back());
  if (current > newest) {
    return Status::FromCode(
        Status::Code::kInvalidArgument, "db",
        "the database has schema version " + std::to_string(current) +
            ", newer than this binary's " + std::to_string(newest) +
            "; use a newer platoonlab");
  }
  for (const Migration& m : migrations) {
    const int v = VersionOf(m);
    if (v <= current) continue;
    s = db.Exec(m.sql);
    if (!s.ok())
      return Status::FromCode(s.code(), "db", m.name + ": " + s.message());
    s = db.Exec("PRAGMA user_version = " + std::to_string(v));
    if (!s.ok()) return s;
  }
  return tx.Commit();
}

}  // namespace platoonlab::store
