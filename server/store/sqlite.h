// A thin RAII wall around SQLite's C API: connections and prepared statements.
#ifndef PLATOONLAB_STORE_SQLITE_H_
#define PLATOONLAB_STORE_SQLITE_H_

#include <sqlite3.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "simcore/status.h"

namespace platoonlab::store {

using simcore::Status;

class Statement;

// The one mapping of an SQLite result code (primary or extended) to a Status
// code: BUSY/LOCKED -> busy, IOERR/FULL/CANTOPEN/READONLY -> I/O error,
// CORRUPT/NOTADB -> corruption, NOMEM/TOOBIG -> resource exhausted,
// INTERRUPT/ABORT -> cancelled, anything else (CONSTRAINT, ...) -> internal.
// Field "db".
Status SqliteStatus(int rc, std::string message);

// A fault of the storage outside the process, as the writer reports it: the
// database is locked elsewhere (BUSY/LOCKED after the busy timeout), the disk
// is full (FULL), or reading or writing failed (IOERR). Such a fault passes
// by itself; work waits for it instead of failing.
enum class StorageFault { kNone, kLocked, kDiskFull, kIoError };
// "database locked", "disk full", "I/O error" (/healthz's reason).
const char* StorageFaultName(StorageFault fault);
// The last BUSY/LOCKED/FULL/IOERR result this thread mapped through
// SqliteStatus, and a reset of it (the writer classifies a failed batch).
StorageFault LastStorageFault();
void ClearLastStorageFault();

// How long a connection waits for a lock held elsewhere before SQLITE_BUSY.
inline constexpr int kBusyTimeoutMs = 10000;
// The WAL's bounds: SQLite checkpoints it into the database once it holds
// kWalAutocheckpointPages pages (4 KiB each: 4 MiB), and a WAL that was reset
// after a checkpoint is cut back to kJournalSizeLimitBytes; the writer also
// checkpoints (PASSIVE, never waiting for readers) every second it writes and
// truncates the WAL to zero when idle (store/writer.cc).
inline constexpr int kWalAutocheckpointPages = 1000;
inline constexpr int64_t kJournalSizeLimitBytes = 64LL << 20;

class Connection {
 public:
  Connection() = default;
  ~Connection();
  Connection(Connection&& other) noexcept : db_(other.db_) {
    other.db_ = nullptr;
  }
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Opens (creating if asked) `path` with WAL, foreign keys, busy_timeout,
  // synchronous=FULL, the WAL's bounds and temporary tables in memory (a full
  // disk does not fail a read that sorts).
  static Status Open(const std::string& path, bool create, Connection* out);

  Status Exec(std::string_view sql);
  Status Prepare(std::string_view sql, Statement* out);
  int64_t LastInsertId() const { return sqlite3_last_insert_rowid(db_); }
  int Changes() const { return sqlite3_changes(db_); }
  sqlite3* raw() const { return db_; }
  std::string LastError() const {
    return db_ ? sqlite3_errmsg(db_) : "no database";
  }

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement() = default;
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(Statement&& other) noexcept : stmt_(other.stmt_) {
    other.stmt_ = nullptr;
  }
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binds are 1-based, as in SQLite.
  Statement& Bind(int i, int64_t v);
  Statement& Bind(int i, double v);
  Statement& Bind(int i, std::string_view v);
  // A text SQLite does not copy: `v` must outlive the statement's next run.
  Statement& BindStatic(int i, std::string_view v);
  Statement& BindNull(int i);
  Statement& Bind(int i, std::optional<double> v) {
    return v ? Bind(i, *v) : BindNull(i);
  }
  // SQLITE_ROW -> true, SQLITE_DONE -> false; errors land in status().
  bool Step();
  Status Run();  // Step to completion, then Reset.
  void Reset();

  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const {
    return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
  }
  std::string Text(int col) const;
  const Status& status() const { return status_; }

 private:
  friend class Connection;
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;
};

// Steps `st` to completion, calling `row` for each result row; the statement's
// status at the end.
Status Drain(Statement& st, const std::function<void(const Statement&)>& row);

// BEGIN IMMEDIATE ... COMMIT, rolled back unless Commit() was called.
class Transaction {
 public:
  explicit Transaction(Connection& c);
  ~Transaction();
  Status Begin();
  Status Commit();

 private:
  Connection& c_;
  bool open_ = false;
};

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_SQLITE_H_
