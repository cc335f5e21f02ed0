// A real `platoonlab serve` process on an ephemeral loopback port with a
// temporary SQLite file, and the small tools the server tests share: an HTTP
// client, raw-socket exchanges, the CLI, and the openapi.json schema checker.
#ifndef PLATOONLAB_TESTS_SERVER_SERVER_PROCESS_H_
#define PLATOONLAB_TESTS_SERVER_SERVER_PROCESS_H_

#include <httplib.h>
#include <sys/types.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace platoonlab::testing {

using nlohmann::json;

// The sanitizer the server under test was built with (PLATOONLAB_SANITIZE:
// "none", "address" or "thread"). ThreadSanitizer runs the server 5-15x
// slower, maps shadow memory as it touches memory and runs a thread of its
// own: the tests that measure time, memory or threads of the process say
// what still holds under it.
inline constexpr std::string_view kSanitizer = PLATOONLAB_SANITIZER;
inline constexpr bool kThreadSanitizer = kSanitizer == "thread";
// How much longer a wait for work to finish may take (not a limit the
// server promises: those stay as they are).
inline constexpr int kSlowdown = kThreadSanitizer ? 15 : 1;

// A fresh directory under $TMPDIR, removed with everything in it.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

class ServerProcess {
 public:
  // `dir` holds the database (t.sqlite) and the log (server.log).
  ServerProcess(std::string dir, std::vector<std::string> extra_args = {});
  ~ServerProcess();  // SIGKILL if still running

  // Starts the server and waits for its "dashboard at" line; false on failure.
  bool Start();
  // Starts the server without waiting for anything (a start-up to interrupt).
  void Spawn();
  // SIGTERM, then waits; returns the exit status (-1 on a timeout).
  int Stop(std::chrono::milliseconds* took = nullptr);
  void Kill9();
  bool running() const { return pid_ > 0; }

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string db() const { return db_.empty() ? dir_ + "/t.sqlite" : db_; }
  // Puts the database elsewhere (the log stays in `dir`).
  void set_db(std::string path) { db_ = std::move(path); }
  // Serves another dashboard folder (--web) than the repository's web/.
  void set_web(std::string path) { web_ = std::move(path); }
  std::string Log() const;
  std::unique_ptr<httplib::Client> Client(const std::string& token = "") const;

 private:
  std::string dir_;
  std::string db_;
  std::string web_;
  std::vector<std::string> extra_;
  void CheckSanitizerReports() const;

  pid_t pid_ = -1;
  int port_ = 0;
  size_t log_offset_ = 0;  // where this run's log starts
};

// The binary under test and the dashboard folder.
std::string PlatoonlabBinary();
std::string WebDir();

// Runs the CLI with `args` (shell-quoted by the caller); its stdout+stderr.
int RunCli(const std::string& args, std::string* output);
std::string ReadFile(const std::string& path);

// Writes `request` to a new connection and reads until the server closes it,
// `timeout` passes or (with `first_only`) one whole response has arrived.
// `closed` (optional) tells whether the server closed the connection.
std::string RawExchange(
    int port, const std::string& request,
    std::chrono::milliseconds timeout = std::chrono::milliseconds(3000),
    bool* closed = nullptr, bool first_only = true);
bool CompleteResponse(const std::string& raw);

// The status code of the first response in raw bytes (0 if none).
int RawStatus(const std::string& response);
// The body of the first response (after the blank line).
std::string RawBody(const std::string& response);

// Every iterations and crashes row of one study in `db`, as text (SQLite's REAL
// to text is exact: %!.17g), in key order: for bit-for-bit comparisons.
std::vector<std::string> StudyRows(const std::string& db, int64_t study_id);
// One integer from `sql` on `db` opened read-only (0 when there is no row).
int64_t QueryInt(const std::string& db, const std::string& sql);

// Polls GET /api/v1/studies/{id} until its status is not accepted/running.
json WaitForStudy(httplib::Client& cli, int64_t id,
                  std::chrono::milliseconds timeout = std::chrono::seconds(60) *
                                                      kSlowdown);

// Checks `value` against schema `schema` of the OpenAPI document `doc`
// (type, enum, required, properties, additionalProperties, items, $ref, oneOf,
// minimum, maximum, minItems, maxLength). Returns the problems found.
std::vector<std::string> ValidateSchema(const json& doc, const json& schema,
                                        const json& value,
                                        const std::string& where = "$");
// The schema of `name` in components/schemas.
json SchemaRef(const std::string& name);

// True when the answer is problem+json with the given status and the members
// RFC 9457 asks for.
bool IsProblem(const httplib::Result& res, int status,
               std::string* why = nullptr);

}  // namespace platoonlab::testing

#endif  // PLATOONLAB_TESTS_SERVER_SERVER_PROCESS_H_
