// A consistent copy of a live database (SQLite's online backup API): safe
// while `platoonlab serve` writes to it, since the copy is read in one read
// transaction of WAL mode, which never blocks the writer (it keeps the WAL
// from being checkpointed past that snapshot until the copy is done).
#ifndef PLATOONLAB_STORE_BACKUP_H_
#define PLATOONLAB_STORE_BACKUP_H_

#include <cstdint>
#include <string>

#include "simcore/status.h"

namespace platoonlab::store {

using simcore::Status;

struct BackupResult {
  int64_t bytes = 0;       // [bytes] size of the copy
  int schema_version = 0;  // [-] the copy's user_version
};

// Copies `db_path` into `out_path`: written to "<out_path>.partial", checked
// (PRAGMA quick_check), switched to a rollback journal so that it is one
// self-contained file, synced, then renamed over `out_path`. On any error
// nothing is left at `out_path` that was not there before.
Status BackupDatabase(const std::string& db_path, const std::string& out_path,
                      BackupResult* result);

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_BACKUP_H_
