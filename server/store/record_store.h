// Studies and their per-iteration and per-crash records in SQLite. The only
// code (with migrations.cc) that writes SQL.
#ifndef PLATOONLAB_STORE_RECORD_STORE_H_
#define PLATOONLAB_STORE_RECORD_STORE_H_

#include <cstdint>
#include <span>
#include <string>

#include "simcore/types.h"
#include "store/sqlite.h"

namespace platoonlab::store {

struct NewStudy {
  std::string name;
  std::string owner;
  std::string status = "accepted";
  int64_t seed = 0;
  std::string algorithms_json;
  std::string mprs_json;
  int64_t iterations = 0;
  std::string config_json;
  std::string created_at;  // RFC 3339 UTC
};

class RecordStore {
 public:
  // Opens (creating) the file and migrates it.
  static Status Open(const std::string& path, RecordStore* out);

  Status CreateStudy(const NewStudy& study, int64_t* id);
  // Writes the records of one chunk of one point in one transaction; a re-run
  // of the same chunk replaces identical rows (harmless).
  Status WriteRecords(int64_t study_id, simcore::Algorithm algorithm, int mpr_index,
                      double mpr, std::span<const simcore::IterationRecord> records);
  Status SetStatus(int64_t study_id, const std::string& status,
                   const std::string& finished_at, int64_t iterations_done);

  Connection& connection() { return db_; }

 private:
  Status PrepareStatements();
  Connection db_;
  Statement insert_iteration_;
  Statement insert_crash_;
};

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_RECORD_STORE_H_
