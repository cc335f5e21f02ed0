#include "store/sqlite.h"

#include "store/fault_vfs.h"

namespace platoonlab::store {
namespace {

thread_local StorageFault t_last_fault = StorageFault::kNone;

}  // namespace

const char* StorageFaultName(StorageFault fault) {
  switch (fault) {
    case StorageFault::kNone:
      return "none";
    case StorageFault::kLocked:
      return "database locked";
    case StorageFault::kDiskFull:
      return "disk full";
    case StorageFault::kIoError:
      return "I/O error";
  }
  return "I/O error";
}

StorageFault LastStorageFault() { return t_last_fault; }
void ClearLastStorageFault() { t_last_fault = StorageFault::kNone; }

Status SqliteStatus(int rc, std::string message) {
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      t_last_fault = StorageFault::kLocked;
      break;
    case SQLITE_FULL:
      t_last_fault = StorageFault::kDiskFull;
      break;
    case SQLITE_IOERR:
      t_last_fault = StorageFault::kIoError;
      break;
    default:
      break;
  }
  // Extended codes carry the primary code in their low byte.
  switch (rc & 0xff) {
    case SQLITE_OK:
    case SQLITE_ROW:
    case SQLITE_DONE:
      return Status::Ok();
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Status::Busy("db", std::move(message));
    case SQLITE_IOERR:
    case SQLITE_FULL:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PROTOCOL:
      return Status::IoError("db", std::move(message));
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
    case SQLITE_FORMAT:
      return Status::Corruption("db", std::move(message));
    case SQLITE_NOMEM:
    case SQLITE_TOOBIG:
      return Status::ResourceExhausted("db", std::move(message));
    case SQLITE_INTERRUPT:
    case SQLITE_ABORT:
      return Status::Cancelled("db", std::move(message));
    default:  // CONSTRAINT, MISMATCH, RANGE, ...: a bug of ours, not input
      return Status::Internal("db", std::move(message));
  }
}

Connection::~Connection() { sqlite3_close_v2(db_); }

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(db_);
    db_ = other.db_;
    other.db_ = nullptr;
  }
  return *this;
}

Status Connection::Open(const std::string& path, bool create, Connection* out) {
  InstallFaultVfsIfAsked();  // a test hook; nothing unless asked for
  Connection c;
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX |
                    (create ? SQLITE_OPEN_CREATE : 0);
  const int rc = sqlite3_open_v2(path.c_str(), &c.db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    return SqliteStatus(rc, "cannot open '" + path + "': " + c.LastError());
  }
  sqlite3_busy_timeout(c.db_, kBusyTimeoutMs);
  for (const std::string& pragma :
       {std::string("PRAGMA journal_mode=WAL"),
        std::string("PRAGMA synchronous=FULL"),
        std::string("PRAGMA foreign_keys=ON"),
        std::string("PRAGMA temp_store=MEMORY"),
        "PRAGMA wal_autocheckpoint=" + std::to_string(kWalAutocheckpointPages),
        "PRAGMA journal_size_limit=" +
            std::to_string(kJournalSizeLimitBytes)}) {
    Status s = c.Exec(pragma);
    if (!s.ok()) return s;
  }
  *out = std::move(c);
  return Status::Ok();
}

Status Connection::Exec(std::string_view sql) {
  char* err = nullptr;
  const std::string text(sql);
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string message = err ? err : "unknown error";
    sqlite3_free(err);
    return SqliteStatus(rc, std::move(message));
  }
  return Status::Ok();
}

Status Connection::Prepare(std::string_view sql, Statement* out) {
  sqlite3_stmt* stmt = nullptr;
  const int rc =
      sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()),
                         SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
  if (rc != SQLITE_OK) return SqliteStatus(rc, LastError());
  Statement s;
  s.stmt_ = stmt;
  *out = std::move(s);
  return Status::Ok();
}

Status Drain(Statement& st, const std::function<void(const Statement&)>& row) {
  while (st.Step()) row(st);
  return st.status();
}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    stmt_ = other.stmt_;
    status_ = other.status_;
    other.stmt_ = nullptr;
  }
  return *this;
}

Statement& Statement::Bind(int i, int64_t v) {
  sqlite3_bind_int64(stmt_, i, v);
  return *this;
}
Statement& Statement::Bind(int i, double v) {
  sqlite3_bind_double(stmt_, i, v);
  return *this;
}
Statement& Statement::Bind(int i, std::string_view v) {
  sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()),
                    SQLITE_TRANSIENT);
  return *this;
}
Statement& Statement::BindStatic(int i, std::string_view v) {
  sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()),
                    SQLITE_STATIC);
  return *this;
}
Statement& Statement::BindNull(int i) {
  sqlite3_bind_null(stmt_, i);
  return *this;
}

bool Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) {
    status_ = SqliteStatus(rc, sqlite3_errmsg(sqlite3_db_handle(stmt_)));
  }
  return false;
}

Status Statement::Run() {
  status_ = Status::Ok();
  while (Step()) {
  }
  Status s = status_;
  Reset();
  return s;
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string Statement::Text(int col) const {
  const unsigned char* p = sqlite3_column_text(stmt_, col);
  return p ? std::string(reinterpret_cast<const char*>(p),
                         static_cast<size_t>(sqlite3_column_bytes(stmt_, col)))
           : std::string();
}

Transaction::Transaction(Connection& c) : c_(c) {}

Transaction::~Transaction() {
  if (open_) (void)c_.Exec("ROLLBACK");
}

Status Transaction::Begin() {
  Status s = c_.Exec("BEGIN IMMEDIATE");
  open_ = s.ok();
  return s;
}

Status Transaction::Commit() {
  Status s = c_.Exec("COMMIT");
  if (s.ok()) open_ = false;
  return s;
}

}  // namespace platoonlab::store
