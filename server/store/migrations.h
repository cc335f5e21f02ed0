// The one migrator: applies migrations/NNNN_*.sql (embedded at build time) in
// one transaction, tracked by PRAGMA user_version.
#ifndef PLATOONLAB_STORE_MIGRATIONS_H_
#define PLATOONLAB_STORE_MIGRATIONS_H_

#include <string>
#include <vector>

#include "store/sqlite.h"

namespace platoonlab::store {

struct Migration {
  std::string name;  // "0001_initial.sql": version = its number
  std::string sql;
};

const std::vector<Migration>& EmbeddedMigrations();

// Brings `db` to the newest schema. A database newer than this binary is
// refused.
Status Migrate(Connection& db,
               const std::vector<Migration>& migrations = EmbeddedMigrations());

// user_version of the schema this binary writes.
int SchemaVersion();

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_MIGRATIONS_H_
