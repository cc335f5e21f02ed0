#include "store/backup.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "store/sqlite.h"

namespace platoonlab::store {
namespace {

// Flushes a file (or, for the folder, the rename) to the disk.
bool SyncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

class RawDb {
 public:
  ~RawDb() { sqlite3_close_v2(db_); }
  int Open(const std::string& path, int flags) {
    return sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  }
  sqlite3* get() const { return db_; }
  std::string Error() const { return db_ ? sqlite3_errmsg(db_) : "no memory"; }

 private:
  sqlite3* db_ = nullptr;
};

// The first column of the first row of `sql` as text.
std::string Scalar(sqlite3* db, const char* sql, int* rc) {
  sqlite3_stmt* st = nullptr;
  *rc = sqlite3_prepare_v2(db, sql, -1, &st, nullptr);
  std::string out;
  if (*rc == SQLITE_OK) {
    *rc = sqlite3_step(st);
    if (*rc == SQLITE_ROW) {
      const unsigned char* t = sqlite3_column_text(st, 0);
      out = t ? reinterpret_cast<const char*>(t) : "";
      *rc = SQLITE_OK;
    }
  }
  sqlite3_finalize(st);
  return out;
}

}  // namespace

Status BackupDatabase(const std::string& db_path, const std::string& out_path,
                      BackupResult* result) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(db_path, ec)) {
    return Status::NotFound("--db", "'" + db_path + "' is not a file");
  }
  if (fs::weakly_canonical(db_path, ec) == fs::weakly_canonical(out_path, ec)) {
    return Status::InvalidArgument("--out", "is the database itself");
  }
  RawDb src;
  // Read-write (not read-only): a WAL reader needs the -shm index; nothing
  // is written.
  int rc = src.Open(db_path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX);
  if (rc != SQLITE_OK) {
    return SqliteStatus(rc, "cannot open '" + db_path + "': " + src.Error());
  }
  sqlite3_busy_timeout(src.get(), 10000);
  Scalar(src.get(), R"sql(SELECT count(*) FROM sqlite_schema)sql", &rc);
  if (rc != SQLITE_OK) {
    return SqliteStatus(
        rc, "'" + db_path + "' is not readable as SQLite: " + src.Error());
  }

  const std::string partial = out_path + ".partial";
  fs::remove(partial, ec);
  Status status = Status::Ok();
  {
    RawDb dst;
    rc = dst.Open(partial, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE |
                               SQLITE_OPEN_NOMUTEX);
    if (rc != SQLITE_OK) {
      status =
          SqliteStatus(rc, "cannot create '" + partial + "': " + dst.Error());
    } else {
      // All pages in one step: one read transaction, so one snapshot. (Steps
      // of a few pages would restart whenever the server commits.)
      sqlite3_backup* b =
          sqlite3_backup_init(dst.get(), "main", src.get(), "main");
      if (!b) {
        status =
            SqliteStatus(sqlite3_errcode(dst.get()), "backup: " + dst.Error());
      } else {
        do {
          rc = sqlite3_backup_step(b, -1);
          if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) sqlite3_sleep(50);
        } while (rc == SQLITE_BUSY || rc == SQLITE_LOCKED || rc == SQLITE_OK);
        sqlite3_backup_finish(b);
        if (rc != SQLITE_DONE) {
          status = SqliteStatus(
              rc, "backup of '" + db_path + "': " + sqlite3_errstr(rc));
        }
      }
    }
    if (status.ok()) {
      const std::string mode =
          Scalar(dst.get(), R"sql(PRAGMA journal_mode=DELETE)sql", &rc);
      if (rc != SQLITE_OK || mode != "delete") {
        status = SqliteStatus(rc == SQLITE_OK ? SQLITE_ERROR : rc,
                              "the copy keeps journal mode '" + mode + "'");
      }
    }
    if (status.ok()) {
      const std::string check =
          Scalar(dst.get(), R"sql(PRAGMA quick_check)sql", &rc);
      if (rc != SQLITE_OK || check != "ok") {
        status = Status::Corruption(
            "--out", "the copy fails quick_check: " + check.substr(0, 200));
      }
    }
    if (status.ok() && result) {
      result->schema_version = std::atoi(
          Scalar(dst.get(), R"sql(PRAGMA user_version)sql", &rc).c_str());
    }
  }
  if (status.ok() && !SyncPath(partial)) {
    status = Status::IoError("--out", "cannot sync '" + partial + "'");
  }
  if (status.ok()) {
    fs::rename(partial, out_path, ec);
    if (ec) {
      status = Status::IoError("--out", "cannot rename '" + partial + "' to '" +
                                            out_path + "': " + ec.message());
    }
  }
  if (!status.ok()) {
    fs::remove(partial, ec);
    fs::remove(partial + "-journal", ec);
    return status;
  }
  fs::path dir = fs::path(out_path).parent_path();
  SyncPath(dir.empty() ? "." : dir.string());
  if (result) result->bytes = static_cast<int64_t>(fs::file_size(out_path, ec));
  return Status::Ok();
}

}  // namespace platoonlab::store
