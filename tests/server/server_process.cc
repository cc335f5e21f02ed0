#include "server_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

namespace platoonlab::testing {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {
// A server that answers before reading the whole body (413) may close the
// connection under a client still writing: a write error, not a signal.
const bool kIgnoreSigpipe = [] {
  signal(SIGPIPE, SIG_IGN);
  return true;
}();
}  // namespace

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string tmpl =
      std::string(base && *base ? base : "/tmp") + "/platoonlab_server_XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  path_ = mkdtemp(buf.data()) ? buf.data() : "";
}

TempDir::~TempDir() {
  std::error_code ec;
  if (!path_.empty()) fs::remove_all(path_, ec);
}

std::string PlatoonlabBinary() { return PLATOONLAB_BINARY; }
std::string WebDir() { return PLATOONLAB_WEB_DIR; }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in),
                     std::istreambuf_iterator<char>());
}

int RunCli(const std::string& args, std::string* output) {
  const std::string cmd = "'" + PlatoonlabBinary() + "' " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

ServerProcess::ServerProcess(std::string dir,
                             std::vector<std::string> extra_args)
    : dir_(std::move(dir)), extra_(std::move(extra_args)) {}

ServerProcess::~ServerProcess() { Kill9(); }

// A sanitizer's report in the server's log fails the test that ran it, even
// when the test got every answer it expected.
void ServerProcess::CheckSanitizerReports() const {
  const std::string log = Log();
  for (const char* mark :
       {"WARNING: ThreadSanitizer:", "ERROR: AddressSanitizer:",
        "ERROR: LeakSanitizer:", "runtime error:"}) {
    const size_t at = log.find(mark);
    if (at != std::string::npos) {
      ADD_FAILURE() << "the server reported " << mark << "\n"
                    << log.substr(at, 4000);
      return;
    }
  }
}

std::string ServerProcess::Log() const {
  const std::string all = ReadFile(dir_ + "/server.log");
  return all.size() > log_offset_ ? all.substr(log_offset_) : "";
}

bool ServerProcess::Start() {
  Spawn();
  const std::regex line(R"(dashboard at http://127\.0\.0\.1:(\d+)/)");
  const auto deadline = Clock::now() + std::chrono::seconds(20) * kSlowdown;
  while (Clock::now() < deadline) {
    std::smatch m;
    const std::string log = Log();
    if (std::regex_search(log, m, line)) {
      port_ = std::stoi(m[1]);
      return true;
    }
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

void ServerProcess::Spawn() {
  log_offset_ = ReadFile(dir_ + "/server.log").size();
  std::vector<std::string> args = {PlatoonlabBinary(),
                                   "serve",
                                   "--listen",
                                   "127.0.0.1:0",
                                   "--db",
                                   db(),
                                   "--web",
                                   web_.empty() ? WebDir() : web_};
  bool has_workers = false;
  for (const auto& a : extra_) has_workers = has_workers || a == "--workers";
  if (!has_workers) args.insert(args.end(), {"--workers", "2"});
  args.insert(args.end(), extra_.begin(), extra_.end());
  pid_ = fork();
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // no orphan server if the test dies
    const int fd = open((dir_ + "/server.log").c_str(),
                        O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
}

int ServerProcess::Stop(std::chrono::milliseconds* took) {
  if (pid_ <= 0) return -1;
  const auto start = Clock::now();
  kill(pid_, SIGTERM);
  const auto deadline = start + std::chrono::seconds(15);
  int status = 0;
  while (Clock::now() < deadline) {
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      CheckSanitizerReports();
      if (took) {
        *took = std::chrono::duration_cast<std::chrono::milliseconds>(
            Clock::now() - start);
      }
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Kill9();
  return -1;
}

void ServerProcess::Kill9() {
  if (pid_ <= 0) return;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  CheckSanitizerReports();
}

std::unique_ptr<httplib::Client> ServerProcess::Client(
    const std::string& token) const {
  auto cli = std::make_unique<httplib::Client>("127.0.0.1", port_);
  cli->set_connection_timeout(5, 0);
  cli->set_read_timeout(30, 0);
  if (!token.empty()) cli->set_bearer_token_auth(token);
  return cli;
}

// Headers and a Content-Length body have arrived.
bool CompleteResponse(const std::string& out) {
  const auto end = out.find("\r\n\r\n");
  if (end == std::string::npos) return false;
  std::smatch m;
  const std::string headers = out.substr(0, end);
  if (!std::regex_search(
          headers, m,
          std::regex(R"(Content-Length: (\d+))", std::regex::icase))) {
    return false;
  }
  return out.size() >= end + 4 + std::stoul(m[1]);
}

std::string RawExchange(int port, const std::string& request,
                        std::chrono::milliseconds timeout, bool* closed,
                        bool first_only) {
  if (closed) *closed = false;
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return "";
  }
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  std::string out;
  size_t sent = 0;
  const auto deadline = Clock::now() + timeout;
  char buf[65536];
  while (Clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (sent < request.size()) p.events |= POLLOUT;
    if (poll(&p, 1, 20) < 0) break;
    if ((p.revents & POLLOUT) && sent < request.size()) {
      const ssize_t n =
          send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
      if (n > 0) sent += static_cast<size_t>(n);
      if (n < 0 && errno != EAGAIN)
        sent = request.size();  // the server closed: stop sending
    }
    if (p.revents & (POLLIN | POLLHUP | POLLERR)) {
      const ssize_t n = recv(fd, buf, sizeof buf, 0);
      if (n > 0) {
        out.append(buf, static_cast<size_t>(n));
        if (first_only && CompleteResponse(out)) break;
      } else if (n == 0 || errno != EAGAIN) {
        if (closed) *closed = true;
        break;
      }
    }
  }
  close(fd);
  return out;
}

int RawStatus(const std::string& response) {
  if (response.compare(0, 9, "HTTP/1.1 ") != 0 || response.size() < 12)
    return 0;
  return std::atoi(response.substr(9, 3).c_str());
}

std::string RawBody(const std::string& response) {
  const auto end = response.find("\r\n\r\n");
  if (end == std::string::npos) return "";
  std::string headers = response.substr(0, end);
  std::smatch m;
  std::string body = response.substr(end + 4);
  if (std::regex_search(
          headers, m,
          std::regex(R"(Content-Length: (\d+))", std::regex::icase))) {
    body = body.substr(0, std::stoul(m[1]));
  }
  return body;
}

std::vector<std::string> StudyRows(const std::string& db, int64_t study_id) {
  sqlite3* h = nullptr;
  std::vector<std::string> rows;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) !=
      SQLITE_OK) {
    sqlite3_close(h);
    return rows;
  }
  for (
      const char* sql :
      {"SELECT algorithm, mpr_index, iteration, printf('%!.17g', mpr), "
       "stream_seed, layout, "
       "crashes, printf('%!.17g', energy_loss_j), printf('%!.17g', min_gap_m), "
       "printf('%!.17g', min_ttc_s), steps, contacts, solver_solves, "
       "solver_fallbacks, "
       "solver_evaluations FROM iterations WHERE study_id = ?1 "
       "ORDER BY algorithm, mpr_index, iteration",
       "SELECT algorithm, mpr_index, iteration, car, printf('%!.17g', time_s), "
       "printf('%!.17g', impact_speed_mps), printf('%!.17g', energy_loss_j), "
       "striker_type, "
       "struck_type FROM crashes WHERE study_id = ?1 ORDER BY algorithm, "
       "mpr_index, "
       "iteration, car"}) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(h, sql, -1, &st, nullptr) != SQLITE_OK) {
      rows.push_back(std::string("error: ") + sqlite3_errmsg(h));
      continue;
    }
    sqlite3_bind_int64(st, 1, study_id);
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::string row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const unsigned char* t = sqlite3_column_text(st, c);
        row += (t ? reinterpret_cast<const char*>(t) : "NULL");
        row += '|';
      }
      rows.push_back(std::move(row));
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(h);
  return rows;
}

int64_t QueryInt(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  int64_t v = 0;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) ==
      SQLITE_OK) {
    sqlite3_busy_timeout(h, 5000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW) {
      v = sqlite3_column_int64(st, 0);
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(h);
  return v;
}

json WaitForStudy(httplib::Client& cli, int64_t id,
                  std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  json study;
  while (Clock::now() < deadline) {
    auto res = cli.Get(("/api/v1/studies/" + std::to_string(id)).c_str());
    if (res && res->status == 200) {
      study = json::parse(res->body);
      const std::string s = study["status"];
      if (s != "accepted" && s != "running") return study;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  return study;
}

namespace {

const json& Resolve(const json& doc, const json& schema) {
  if (schema.is_object() && schema.contains("$ref")) {
    std::string ref = schema["$ref"];  // "#/components/schemas/Name"
    const json* at = &doc;
    std::stringstream parts(ref.substr(2));
    for (std::string p; std::getline(parts, p, '/');) at = &(*at)[p];
    return Resolve(doc, *at);
  }
  return schema;
}

bool HasType(const json& v, const std::string& t) {
  if (t == "null") return v.is_null();
  if (t == "object") return v.is_object();
  if (t == "array") return v.is_array();
  if (t == "string") return v.is_string();
  if (t == "boolean") return v.is_boolean();
  if (t == "integer") return v.is_number_integer();
  if (t == "number") return v.is_number();
  return false;
}

}  // namespace

json SchemaRef(const std::string& name) {
  return {{"$ref", "#/components/schemas/" + name}};
}

std::vector<std::string> ValidateSchema(const json& doc, const json& raw,
                                        const json& v,
                                        const std::string& where) {
  std::vector<std::string> errs;
  const json& s = Resolve(doc, raw);
  if (!s.is_object()) return errs;
  if (s.contains("oneOf")) {
    int matches = 0;
    for (const json& alt : s["oneOf"])
      matches += ValidateSchema(doc, alt, v, where).empty();
    if (matches != 1)
      errs.push_back(where + ": matches " + std::to_string(matches) +
                     " of oneOf's schemas");
    return errs;
  }
  if (s.contains("type")) {
    bool ok = false;
    if (s["type"].is_array()) {
      for (const auto& t : s["type"]) ok = ok || HasType(v, t);
    } else {
      ok = HasType(v, s["type"]);
    }
    if (!ok) {
      errs.push_back(where + ": " + v.dump().substr(0, 60) +
                     " is not of type " + s["type"].dump());
      return errs;
    }
  }
  if (s.contains("enum")) {
    bool ok = false;
    for (const auto& e : s["enum"]) ok = ok || e == v;
    if (!ok)
      errs.push_back(where + ": " + v.dump() + " is not in " +
                     s["enum"].dump());
  }
  if (v.is_number()) {
    if (s.contains("minimum") && v.get<double>() < s["minimum"].get<double>()) {
      errs.push_back(where + ": " + v.dump() + " < minimum");
    }
    if (s.contains("maximum") && v.get<double>() > s["maximum"].get<double>()) {
      errs.push_back(where + ": " + v.dump() + " > maximum");
    }
  }
  if (v.is_string() && s.contains("maxLength") &&
      v.get<std::string>().size() > s["maxLength"].get<size_t>()) {
    errs.push_back(where + ": string longer than maxLength");
  }
  if (v.is_object()) {
    if (s.contains("required")) {
      for (const auto& r : s["required"]) {
        if (!v.contains(r.get<std::string>()))
          errs.push_back(where + ": missing " + r.dump());
      }
    }
    for (const auto& [k, item] : v.items()) {
      if (s.contains("properties") && s["properties"].contains(k)) {
        auto sub =
            ValidateSchema(doc, s["properties"][k], item, where + "." + k);
        errs.insert(errs.end(), sub.begin(), sub.end());
      } else if (s.contains("additionalProperties")) {
        const json& ap = s["additionalProperties"];
        if (ap.is_boolean() && !ap.get<bool>()) {
          errs.push_back(where + ": unexpected member '" + k + "'");
        } else if (ap.is_object()) {
          auto sub = ValidateSchema(doc, ap, item, where + "." + k);
          errs.insert(errs.end(), sub.begin(), sub.end());
        }
      }
    }
  }
  if (v.is_array()) {
    if (s.contains("minItems") && v.size() < s["minItems"].get<size_t>()) {
      errs.push_back(where + ": fewer items than minItems");
    }
    if (s.contains("items")) {
      for (size_t i = 0; i < v.size(); ++i) {
        auto sub = ValidateSchema(doc, s["items"], v[i],
                                  where + "[" + std::to_string(i) + "]");
        errs.insert(errs.end(), sub.begin(), sub.end());
        if (errs.size() > 20) break;
      }
    }
  }
  return errs;
}

bool IsProblem(const httplib::Result& res, int status, std::string* why) {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!res) return fail("no answer");
  if (res->status != status) {
    return fail("status " + std::to_string(res->status) + " (want " +
                std::to_string(status) + "): " + res->body.substr(0, 300));
  }
  if (res->get_header_value("Content-Type") != "application/problem+json") {
    return fail("Content-Type '" + res->get_header_value("Content-Type") + "'");
  }
  json j = json::parse(res->body, nullptr, false);
  if (!j.is_object() || !j.contains("type") || !j.contains("title") ||
      !j.contains("detail") || j.value("status", 0) != status) {
    return fail("not a problem document: " + res->body.substr(0, 300));
  }
  return true;
}

}  // namespace platoonlab::testing
