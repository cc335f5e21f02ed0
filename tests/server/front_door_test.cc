// The HTTP layer's own defences, with no proxy in front (the embedded default
// and the Docker image): one byte range at most, rejected requests close
// their connection, fast compression, a whole-request deadline with a
// per-peer connection cap against slow clients, the trusted proxy's
// X-Forwarded-For, and `platoonlab backup` of a live database.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "hostile_clients.h"
#include "server_process.h"

namespace platoonlab::testing {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

std::string Gunzip(const std::string& data) {
  z_stream z{};
  inflateInit2(&z, 15 + 16);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  std::string out;
  char buf[65536];
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof buf - z.avail_out);
  }
  inflateEnd(&z);
  return rc == Z_STREAM_END ? out : "<not gzip>";
}

// The value of header `name` in a raw response ("" when absent).
std::string RawHeader(const std::string& raw, const std::string& name) {
  const std::string head = raw.substr(0, raw.find("\r\n\r\n"));
  std::string lower_head = head, lower_name = name + ":";
  std::transform(lower_head.begin(), lower_head.end(), lower_head.begin(),
                 ::tolower);
  std::transform(lower_name.begin(), lower_name.end(), lower_name.begin(),
                 ::tolower);
  const auto at = lower_head.find("\r\n" + lower_name);
  if (at == std::string::npos) return "";
  const auto from = at + 2 + lower_name.size();
  std::string v = head.substr(from, head.find("\r\n", from) - from);
  while (!v.empty() && v.front() == ' ') v.erase(0, 1);
  return v;
}

std::string Hex(size_t n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%zx", n);
  return buf;
}

int CountOf(const std::string& hay, const std::string& needle) {
  int n = 0;
  for (auto at = hay.find(needle); at != std::string::npos;
       at = hay.find(needle, at + 1))
    ++n;
  return n;
}

class FrontDoorTest : public ::testing::Test {
 protected:
  void StartServer(std::vector<std::string> args = {}) {
    server_ = std::make_unique<ServerProcess>(dir_.path(), std::move(args));
    ASSERT_TRUE(server_->Start()) << server_->Log();
    target_.port = server_->port();
  }
  void ExpectServing() {
    auto res = server_->Client()->Get("/healthz");
    ASSERT_TRUE(res) << "the server stopped answering";
    EXPECT_EQ(res->status, 200);
  }
  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  Target target_;
};

const std::string kCss = "/css/app.css";

TEST_F(FrontDoorTest, AtMostOneRangeAndNeverMoreThanTheEntity) {
  StartServer();
  const std::string file = ReadFile(WebDir() + kCss);
  ASSERT_GT(file.size(), 1000u);
  const std::string n = std::to_string(file.size());
  auto get = [&](const std::string& headers) {
    return Exchange(target_,
                    "GET " + kCss + " HTTP/1.1\r\nHost: localhost\r\n" +
                        headers + "Connection: close\r\n\r\n",
                    milliseconds(3000));
  };
  // 100 ranges (httplib alone answered 100 copies in one multipart body).
  std::string many = "Range: bytes=0-";
  for (int i = 1; i < 100; ++i) many += ",0-";
  std::string raw = get(many + "\r\n");
  EXPECT_EQ(RawStatus(raw), 200) << raw.substr(0, 300);
  EXPECT_EQ(RawBody(raw), file);
  EXPECT_EQ(RawHeader(raw, "Content-Length"), n);
  // As many as an 8 KB header line holds.
  std::string most = "Range: bytes=0-1";
  while (most.size() < 8000) most += ",0-1";
  raw = get(most + "\r\n");
  EXPECT_TRUE(RawStatus(raw) == 200 || RawStatus(raw) == 416)
      << raw.substr(0, 300);
  EXPECT_LE(RawBody(raw).size(), file.size());
  // One range: exactly those bytes.
  raw = get("Range: bytes=10-109\r\n");
  EXPECT_EQ(RawStatus(raw), 206);
  EXPECT_EQ(RawBody(raw), file.substr(10, 100));
  EXPECT_EQ(RawHeader(raw, "Content-Range"), "bytes 10-109/" + n);
  raw = get("Range: bytes=-20\r\n");
  EXPECT_EQ(RawStatus(raw), 206);
  EXPECT_EQ(RawBody(raw), file.substr(file.size() - 20));
  raw = get("Range: bytes=100-99999999\r\n");
  EXPECT_EQ(RawStatus(raw), 206);
  EXPECT_EQ(RawBody(raw), file.substr(100));
  // A range past the end: 416 naming the size.
  raw = get("Range: bytes=" + n + "-\r\n");
  EXPECT_EQ(RawStatus(raw), 416) << raw.substr(0, 300);
  EXPECT_EQ(RawHeader(raw, "Content-Range"), "bytes */" + n);
  EXPECT_NE(raw.find("application/problem+json"), std::string::npos);
  // A range of another version (If-Range): the whole entity.
  raw = get("Range: bytes=0-9\r\nIf-Range: \"stale\"\r\n");
  EXPECT_EQ(RawStatus(raw), 200);
  EXPECT_EQ(RawBody(raw), file);
  // Ranges with gzip offered: the identity bytes of the range.
  raw = get("Range: bytes=0-9\r\nAccept-Encoding: gzip\r\n");
  EXPECT_EQ(RawStatus(raw), 206);
  EXPECT_EQ(RawBody(raw), file.substr(0, 10));
  EXPECT_EQ(RawHeader(raw, "Content-Encoding"), "");
  ExpectServing();
}

TEST_F(FrontDoorTest, ARejectedRequestClosesItsConnection) {
  StartServer();
  const std::string smuggled =
      "GET /healthz?smuggled=1 HTTP/1.1\r\nHost: localhost\r\n\r\n";
  struct Case {
    const char* name;
    std::string request;
    int status;
  };
  const std::vector<Case> cases = {
      {"body above the limit",
       "POST /api/v1/studies HTTP/1.1\r\nHost: localhost\r\nContent-Type: "
       "application/json\r\nContent-Length: 2000000\r\n\r\n" +
           smuggled,
       413},
      {"chunked body",
       "POST /api/v1/studies HTTP/1.1\r\nHost: localhost\r\nContent-Type: "
       "application/json\r\nTransfer-Encoding: chunked\r\n\r\n" +
           Hex(smuggled.size()) + "\r\n" + smuggled + "\r\n0\r\n\r\n",
       411},
      {"chunked and a length",
       "POST /api/v1/studies HTTP/1.1\r\nHost: localhost\r\nContent-Type: "
       "application/json\r\nContent-Length: 4\r\nTransfer-Encoding: "
       "chunked\r\n\r\n0\r\n\r\n" +
           smuggled,
       411},
      {"two lengths",
       "POST /api/v1/studies HTTP/1.1\r\nHost: localhost\r\nContent-Length: "
       "0\r\nContent-Length: 44\r\n\r\n" +
           smuggled,
       400},
      {"compressed body",
       "POST /api/v1/studies HTTP/1.1\r\nHost: localhost\r\nContent-Encoding: "
       "gzip\r\nContent-Length: 44\r\n\r\n" +
           smuggled,
       415},
      {"bad request line", "GET /healthz HTTP/1.1 junk\r\n\r\n" + smuggled,
       400},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    bool closed = false;
    const std::string raw = Exchange(target_, c.request, milliseconds(4000),
                                     &closed, /*first_only=*/false);
    EXPECT_EQ(RawStatus(raw), c.status) << raw.substr(0, 300);
    EXPECT_TRUE(closed);
    EXPECT_EQ(CountOf(raw, "HTTP/1.1 "), 1) << raw;
  }
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_EQ(server_->Log().find("smuggled"), std::string::npos)
      << server_->Log();
  // A request that was answered normally keeps its connection.
  bool closed = false;
  const std::string two =
      Exchange(target_,
               "GET /healthz HTTP/1.1\r\nHost: localhost\r\n\r\nGET /healthz "
               "HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n",
               milliseconds(4000), &closed, /*first_only=*/false);
  EXPECT_EQ(CountOf(two, "HTTP/1.1 200"), 2) << two;
  ExpectServing();
}

TEST_F(FrontDoorTest, HeaderSectionsAreCappedWhileRead) {
  StartServer();
  // 200 kB of short header lines, sent as fast as possible: refused once the
  // stream's cap (8 KiB + 8 x 16 KiB) is passed, not after reading it all.
  std::string req = "GET /healthz HTTP/1.1\r\nHost: localhost\r\n";
  while (req.size() < 200000) req += "X-Pad: 0123456789abcdef\r\n";
  bool closed = false;
  const std::string raw =
      Exchange(target_, req + "\r\n", milliseconds(4000), &closed, false);
  EXPECT_EQ(RawStatus(raw), 431) << raw.substr(0, 300);
  EXPECT_TRUE(closed);
  // A request line of 200 kB: the same cap.
  const std::string line = Exchange(target_, "GET /" + std::string(200000, 'a'),
                                    milliseconds(4000), &closed, false);
  EXPECT_EQ(RawStatus(line), 431) << line.substr(0, 300);
  ExpectServing();
}

TEST_F(FrontDoorTest, CompressesWithGzipWhateverElseIsOffered) {
  StartServer();
  auto get = [&](const std::string& path, const std::string& headers) {
    return Exchange(target_,
                    "GET " + path + " HTTP/1.1\r\nHost: localhost\r\n" +
                        headers + "Connection: close\r\n\r\n",
                    milliseconds(5000));
  };
  const std::string path = "/api/v1/openapi.json";
  const std::string plain = RawBody(get(path, ""));
  ASSERT_GT(plain.size(), 4096u);
  // What every browser sends: gzip (never httplib's slow brotli).
  std::string raw = get(path, "Accept-Encoding: gzip, deflate, br\r\n");
  EXPECT_EQ(RawStatus(raw), 200);
  EXPECT_EQ(RawHeader(raw, "Content-Encoding"), "gzip");
  EXPECT_EQ(RawHeader(raw, "Vary"), "Accept-Encoding");
  EXPECT_LT(RawBody(raw).size(), plain.size() / 3);
  EXPECT_EQ(Gunzip(RawBody(raw)), plain);
  EXPECT_EQ(RawHeader(raw, "ETag").rfind("W/", 0), 0u);
  // The weak tag still matches the conditional request.
  raw = get(path, "Accept-Encoding: gzip\r\nIf-None-Match: " +
                      RawHeader(raw, "ETag") + "\r\n");
  EXPECT_EQ(RawStatus(raw), 304) << raw.substr(0, 300);
  for (const char* refusal :
       {"br", "gzip;q=0, br", "identity", "deflate", "*;q=0"}) {
    SCOPED_TRACE(refusal);
    raw = get(path, std::string("Accept-Encoding: ") + refusal + "\r\n");
    EXPECT_EQ(RawHeader(raw, "Content-Encoding"), "");
    EXPECT_EQ(RawBody(raw), plain);
  }
  raw = get(path, "Accept-Encoding: *\r\n");
  EXPECT_EQ(RawHeader(raw, "Content-Encoding"), "gzip");
  // Small answers go as they are.
  raw = get("/healthz", "Accept-Encoding: gzip\r\n");
  EXPECT_EQ(RawHeader(raw, "Content-Encoding"), "");

  // A streamed CSV: gzip piece by piece, the same rows.
  auto cli = server_->Client();
  auto res =
      cli->Post("/api/v1/studies",
                R"({"algorithms": ["SD"], "mpr": [0.5], "iterations": 300})",
                "application/json");
  ASSERT_EQ(res->status, 201);
  const int64_t id = json::parse(res->body)["id"];
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
  const std::string csv_path =
      "/api/v1/studies/" + std::to_string(id) + "/iterations?format=csv";
  httplib::Client raw_cli("127.0.0.1", server_->port());
  raw_cli.set_decompress(false);
  auto csv = raw_cli.Get(csv_path.c_str());
  ASSERT_TRUE(csv && csv->status == 200);
  auto gz = raw_cli.Get(csv_path.c_str(), {{"Accept-Encoding", "gzip, br"}});
  ASSERT_TRUE(gz && gz->status == 200);
  EXPECT_EQ(gz->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(gz->get_header_value("X-Accel-Buffering"), "no");
  EXPECT_GT(CountOf(csv->body, "\n"), 300);
  EXPECT_EQ(Gunzip(gz->body), csv->body);
  EXPECT_LT(gz->body.size(), csv->body.size() / 2);
}

// 200 connections from 127.0.0.1 trickle a header byte every second; a second
// client (127.0.0.2) is still answered at once, the trickling connections are
// closed with 408 by the 10 s deadline (or refused at once with 503 above the
// per-peer cap), and SIGTERM still stops the server within 5 s.
TEST_F(FrontDoorTest, SlowClientsHoldNeitherThreadsNorShutdown) {
  StartServer();
  Tricklers slow(target_, "127.0.0.1", 200, milliseconds(1000));
  ASSERT_EQ(slow.opened(), 200);
  std::this_thread::sleep_for(milliseconds(500));
  const ProbeStats probes = Probe(target_, "127.0.0.2", 50, milliseconds(40));
  std::printf(
      "[ slow clients ] direct: 50 probes from 127.0.0.2 while 200 connections "
      "trickle: p50 %.1f ms, p99 %.1f ms, max %.1f ms, failed %d\n",
      probes.p50_ms, probes.p99_ms, probes.max_ms, probes.failed);
  EXPECT_EQ(probes.failed, 0);
  EXPECT_LT(probes.p99_ms, kProbeP99BoundMs);
  // Wait out the deadline: the held ones get 408 at 10 s.
  std::this_thread::sleep_until(slow.all_open() + milliseconds(12500));
  const std::vector<Tricklers::Closed> closed = slow.Stop();
  EXPECT_EQ(closed.size(), 200u) << "connections still open after 12 s";
  int refused = 0, timed_out = 0;
  for (const auto& c : closed) {
    if (RawStatus(c.received) == 503) {
      ++refused;
      EXPECT_LT(c.after_s, 3.0);
    } else {
      EXPECT_EQ(RawStatus(c.received), 408) << c.received.substr(0, 200);
      EXPECT_GT(c.after_s, 8.5);
      EXPECT_LT(c.after_s, 12.0);
      ++timed_out;
    }
  }
  EXPECT_EQ(timed_out, 24) << "three quarters of 32 threads per address";
  EXPECT_EQ(refused, 200 - timed_out);
  EXPECT_NE(server_->Log().find("over the per-address limit of 24"),
            std::string::npos);

  // SIGTERM while slow clients hold every connection they can.
  Tricklers again(target_, "127.0.0.1", 50, milliseconds(1000));
  std::this_thread::sleep_for(milliseconds(500));
  milliseconds took{};
  EXPECT_EQ(server_->Stop(&took), 0) << server_->Log();
  EXPECT_LT(took.count(), 5000);
}

TEST_F(FrontDoorTest, TrustedProxyNamesTheClientAndImpliesAuth) {
  std::string out;
  EXPECT_EQ(RunCli("serve --trust-proxy 127.0.0.1 --auth off --db " +
                       dir_.File("x.sqlite"),
                   &out),
            2);
  EXPECT_NE(out.find("--trust-proxy needs auth on"), std::string::npos) << out;
  EXPECT_EQ(
      RunCli("serve --trust-proxy proxy.example --db " + dir_.File("x.sqlite"),
             &out),
      2);
  EXPECT_NE(out.find("is not an IP address"), std::string::npos) << out;

  StartServer({"--trust-proxy", "127.0.0.1", "--http-threads", "8"});
  EXPECT_NE(server_->Log().find("auth on"), std::string::npos);
  EXPECT_EQ(server_->Client()->Get("/api/v1/studies")->status, 401);
  const std::string req =
      "GET /healthz?via=%s HTTP/1.1\r\nHost: localhost\r\nX-Forwarded-For: "
      "6.6.6.6, "
      "203.0.113.7\r\nConnection: close\r\n\r\n";
  auto ask = [&](const std::string& via, const std::string& source) {
    std::string r = req;
    r.replace(r.find("%s"), 2, via);
    return RawStatus(
        Exchange(target_, r, milliseconds(3000), nullptr, true, source));
  };
  EXPECT_EQ(ask("proxy", "127.0.0.1"), 200);
  EXPECT_EQ(ask("other", "127.0.0.2"), 200);
  std::this_thread::sleep_for(milliseconds(100));
  const std::string log = server_->Log();
  // From the proxy: the last X-Forwarded-For element; from anyone else: the
  // socket's peer, whatever the header says.
  EXPECT_NE(log.find("http 203.0.113.7 \"GET /healthz?via=proxy\""),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("http 127.0.0.2 \"GET /healthz?via=other\""),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("6.6.6.6"), std::string::npos);

  // The proxy is not capped per connection, but each client it names is
  // capped per request in flight (8 threads: 6 each).
  std::vector<std::unique_ptr<ClientConn>> held;
  for (int i = 0; i < 7; ++i) {
    held.push_back(ClientConn::Open(target_, "127.0.0.1"));
    ASSERT_TRUE(held.back());
    held.back()->Send(
        "POST /api/v1/studies HTTP/1.1\r\nHost: localhost\r\nX-Forwarded-For: "
        "198.51.100.9\r\nContent-Type: application/json\r\nContent-Length: "
        "10\r\n\r\n");
    std::this_thread::sleep_for(milliseconds(100));
  }
  std::string answer;
  held.back()->Receive(&answer, milliseconds(1500));
  EXPECT_EQ(RawStatus(answer), 503) << answer.substr(0, 300);
  EXPECT_NE(answer.find("requests in flight"), std::string::npos);
  std::string first;
  held.front()->Receive(&first, milliseconds(100));
  EXPECT_EQ(first, "") << "the first six are still being read";
  held.clear();
  // Another client through the same proxy is served meanwhile.
  EXPECT_EQ(ask("again", "127.0.0.1"), 200);
}

TEST_F(FrontDoorTest, BackupOfARunningStudyOpensAndResumes) {
  StartServer();
  auto cli = server_->Client();
  // ~1 s of TKED on two workers: the backup lands in the middle.
  const json body = {
      {"algorithms", {"TKED"}}, {"mpr", {0.5}}, {"iterations", 400}};
  auto res = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_EQ(res->status, 201);
  const int64_t id = json::parse(res->body)["id"];
  // Back up while chunks are being committed: once the first are in.
  const std::string study_path = "/api/v1/studies/" + std::to_string(id);
  for (int i = 0; i < 2000; ++i) {
    if (json::parse(cli->Get(study_path.c_str())->body)["iterations_done"] >=
        16)
      break;
    std::this_thread::sleep_for(milliseconds(10));
  }
  std::string out;
  const std::string copy = dir_.File("copy.sqlite");
  ASSERT_EQ(RunCli("backup --db " + server_->db() + " --out " + copy, &out), 0)
      << out;
  EXPECT_NE(out.find("schema version"), std::string::npos) << out;
  const json during = json::parse(cli->Get(study_path.c_str())->body);
  EXPECT_EQ(during["status"], "running") << "the backup came too late";

  // The copy is one consistent file: its progress counts its records.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(copy.c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  auto scalar = [&](const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK)
        << sql;
    std::string v;
    if (sqlite3_step(st) == SQLITE_ROW) {
      const unsigned char* t = sqlite3_column_text(st, 0);
      v = t ? reinterpret_cast<const char*>(t) : "";
    }
    sqlite3_finalize(st);
    return v;
  };
  EXPECT_EQ(scalar("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(scalar("PRAGMA journal_mode"), "delete");
  const std::string sid = std::to_string(id);
  const long done = std::stol(
      scalar("SELECT iterations_done FROM studies WHERE id = " + sid));
  const long rows = std::stol(
      scalar("SELECT count(*) FROM iterations WHERE study_id = " + sid));
  sqlite3_close(db);
  EXPECT_GT(done, 0);
  EXPECT_LT(done, 400);
  EXPECT_EQ(rows, done);
  std::printf("[ backup ] copied during the study at %ld of 400 iterations\n",
              done);

  // A server on the copy resumes the study to the same summary.
  const json original = WaitForStudy(*cli, id, std::chrono::seconds(90));
  ASSERT_EQ(original["status"], "successful");
  const std::string summary =
      cli->Get(("/api/v1/studies/" + sid + "/summary").c_str())->body;
  TempDir restored_dir;
  std::rename(copy.c_str(), (restored_dir.path() + "/t.sqlite").c_str());
  ServerProcess restored(restored_dir.path());
  ASSERT_TRUE(restored.Start()) << restored.Log();
  auto rcli = restored.Client();
  EXPECT_EQ(WaitForStudy(*rcli, id, std::chrono::seconds(90))["status"],
            "successful");
  EXPECT_EQ(rcli->Get(("/api/v1/studies/" + sid + "/summary").c_str())->body,
            summary);

  // Refusals: no such database, the database itself, a missing option.
  EXPECT_EQ(RunCli("backup --db " + dir_.File("none.sqlite") + " --out " +
                       dir_.File("o.sqlite"),
                   &out),
            1);
  EXPECT_EQ(
      RunCli("backup --db " + server_->db() + " --out " + server_->db(), &out),
      2);
  EXPECT_EQ(RunCli("backup --db " + server_->db(), &out), 2);
  EXPECT_NE(out.find("--out"), std::string::npos);
}

}  // namespace
}  // namespace platoonlab::testing
