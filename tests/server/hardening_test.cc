// One test per hardening item of the HTTP layer (cpp-httplib 0.11.4 predates
// upstream fixes for chunked/compressed bodies past the payload limit,
// unbounded headers and spoofable REMOTE_ADDR), plus graceful shutdown.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>
#include <zlib.h>

#include <fstream>
#include <regex>
#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// Kilobytes of a /proc/<pid>/status field (VmRSS, Threads).
long ProcStatus(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field + ":", 0) == 0)
      return std::stol(line.substr(field.size() + 1));
  }
  return -1;
}

std::string Gzip(const std::string& data) {
  z_stream z{};
  deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, 31, 9,
               Z_DEFAULT_STRATEGY);  // 31: gzip
  std::string out(deflateBound(&z, data.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

std::string ProblemDetail(const std::string& raw) {
  json j = json::parse(RawBody(raw), nullptr, false);
  return j.is_object() ? j.value("detail", "") : "";
}

class HardeningTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<ServerProcess>(
        dir_.path(), std::vector<std::string>{"--http-threads", "4"});
    ASSERT_TRUE(server_->Start()) << server_->Log();
  }
  void ExpectServing() {
    auto res = server_->Client()->Get("/healthz");
    ASSERT_TRUE(res) << "the server stopped answering";
    EXPECT_EQ(res->status, 200);
  }
  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
};

const std::string kPost =
    "POST /api/v1/studies HTTP/1.1\r\nHost: localhost\r\nContent-Type: "
    "application/json\r\n";

TEST_F(HardeningTest, ChunkedBodyOf5MiBGets411UnreadAndNoMemory) {
  // Measured from a serving server: its threads start after the "dashboard
  // at" line, and their stacks (with ThreadSanitizer's shadow of them, ~2 MiB
  // more) would count as the body's otherwise.
  ExpectServing();
  const long rss_before = ProcStatus(server_->pid(), "VmRSS");
  std::string req = kPost + "Transfer-Encoding: chunked\r\n\r\n";
  const std::string chunk(64 * 1024, 'a');
  char size[32];
  std::snprintf(size, sizeof size, "%zx\r\n", chunk.size());
  for (int i = 0; i < 80; ++i) req += size + chunk + "\r\n";  // 5 MiB
  req += "0\r\n\r\n";
  const std::string raw = RawExchange(server_->port(), req, milliseconds(4000));
  EXPECT_EQ(RawStatus(raw), 411) << raw.substr(0, 300);
  EXPECT_NE(raw.find("application/problem+json"), std::string::npos);
  EXPECT_NE(ProblemDetail(raw).find("Transfer-Encoding"), std::string::npos);
  EXPECT_LT(ProcStatus(server_->pid(), "VmRSS") - rss_before, 4 * 1024)
      << "kB grew";
  ExpectServing();
}

TEST_F(HardeningTest, GzipBombGets415BeforeDecompression) {
  const std::string bomb =
      Gzip(std::string(200 << 20, '\0'));  // 200 MiB of zeros
  ASSERT_LT(bomb.size(), 512u << 10);
  const long rss_before = ProcStatus(server_->pid(), "VmRSS");
  const std::string raw = RawExchange(
      server_->port(), kPost + "Content-Encoding: gzip\r\nContent-Length: " +
                           std::to_string(bomb.size()) + "\r\n\r\n" + bomb);
  EXPECT_EQ(RawStatus(raw), 415) << raw.substr(0, 300);
  EXPECT_NE(ProblemDetail(raw).find("Content-Encoding 'gzip'"),
            std::string::npos);
  EXPECT_LT(ProcStatus(server_->pid(), "VmRSS") - rss_before, 8 * 1024)
      << "kB grew";
  ExpectServing();
}

TEST_F(HardeningTest, BodyAbove1MiBGets413) {
  // Announced: answered at once, before any body byte is sent.
  std::string raw =
      RawExchange(server_->port(), kPost + "Content-Length: 2097152\r\n\r\n",
                  milliseconds(2000));
  EXPECT_EQ(RawStatus(raw), 413) << raw.substr(0, 300);
  EXPECT_NE(ProblemDetail(raw).find("limit is 1048576 bytes"),
            std::string::npos);
  // Sent: 1.5 MiB of JSON.
  const std::string big = "{\"name\":\"" + std::string(1536 << 10, 'x') + "\"}";
  raw = RawExchange(server_->port(),
                    kPost + "Content-Length: " + std::to_string(big.size()) +
                        "\r\n\r\n" + big);
  EXPECT_EQ(RawStatus(raw), 413) << raw.substr(0, 300);
  EXPECT_NE(raw.find("application/problem+json"), std::string::npos);
  std::string why;
  // Exactly at the limit is let through (and fails validation instead).
  const std::string edge =
      "{\"name\":\"" + std::string((1 << 20) - 11, 'x') + "\"}";
  ASSERT_EQ(edge.size(), 1u << 20);
  EXPECT_TRUE(IsProblem(
      server_->Client()->Post("/api/v1/studies", edge, "application/json"), 400,
      &why))
      << why;
  ExpectServing();
}

TEST_F(HardeningTest, PostWithoutContentLengthGets411AndBadLengthsGet400) {
  std::string raw =
      RawExchange(server_->port(), kPost + "\r\n{}", milliseconds(2000));
  EXPECT_EQ(RawStatus(raw), 411) << raw.substr(0, 300);
  raw = RawExchange(server_->port(),
                    kPost + "Content-Length: 2\r\nContent-Length: 3\r\n\r\n{}",
                    milliseconds(2000));
  EXPECT_EQ(RawStatus(raw), 400) << raw.substr(0, 300);
  raw = RawExchange(server_->port(), kPost + "Content-Length: -1\r\n\r\n{}",
                    milliseconds(2000));
  EXPECT_EQ(RawStatus(raw), 400) << raw.substr(0, 300);
  raw = RawExchange(server_->port(),
                    kPost + "Content-Length: 2\r\nExpect: magic\r\n\r\n{}",
                    milliseconds(2000));
  EXPECT_EQ(RawStatus(raw), 417) << raw.substr(0, 300);
  ExpectServing();
}

// The header limits, one test each.
TEST_F(HardeningTest, AHeaderLineAbove8KiBGets400) {
  // One 100 kB header line: httplib's own line limit, with our envelope.
  std::string raw =
      RawExchange(server_->port(),
                  "GET /healthz HTTP/1.1\r\nHost: localhost\r\nX-Big: " +
                      std::string(100000, 'a') + "\r\n\r\n",
                  milliseconds(3000));
  EXPECT_EQ(RawStatus(raw), 400) << raw.substr(0, 300);
  EXPECT_NE(raw.find("application/problem+json"), std::string::npos);
  ExpectServing();
}

TEST_F(HardeningTest, AHeaderSectionAbove16KiBGets431) {
  // Many lines under the line limit, 64 kB together: 431 from the guard.
  std::string many = "GET /healthz HTTP/1.1\r\nHost: localhost\r\n";
  for (int i = 0; i < 16; ++i)
    many +=
        "X-Pad-" + std::to_string(i) + ": " + std::string(4000, 'p') + "\r\n";
  const std::string raw =
      RawExchange(server_->port(), many + "\r\n", milliseconds(3000));
  EXPECT_EQ(RawStatus(raw), 431) << raw.substr(0, 300);
  EXPECT_NE(ProblemDetail(raw).find("the limits are 16384 bytes"),
            std::string::npos);
  ExpectServing();
}

TEST_F(HardeningTest, MoreThan100HeaderFieldsGet431) {
  std::string count = "GET /healthz HTTP/1.1\r\nHost: localhost\r\n";
  for (int i = 0; i < 150; ++i) count += "X-" + std::to_string(i) + ": 1\r\n";
  const std::string raw =
      RawExchange(server_->port(), count + "\r\n", milliseconds(3000));
  EXPECT_EQ(RawStatus(raw), 431) << raw.substr(0, 300);
  EXPECT_NE(ProblemDetail(raw).find("100 fields"), std::string::npos);
  ExpectServing();
}

TEST_F(HardeningTest, ARequestTargetAbove8KiBGets414) {
  const std::string raw =
      RawExchange(server_->port(),
                  "GET /" + std::string(10000, 'u') +
                      " HTTP/1.1\r\nHost: localhost\r\n\r\n",
                  milliseconds(3000));
  EXPECT_EQ(RawStatus(raw), 414) << raw.substr(0, 300);
  ExpectServing();
}

TEST_F(HardeningTest, ReadTimeoutClosesAStalledRequest) {
  const auto t0 = Clock::now();
  bool closed = false;
  const std::string raw = RawExchange(
      server_->port(), "GET /healthz HTTP/1.1\r\nHost: localhost\r\n",
      milliseconds(9000), &closed, /*first_only=*/false);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_TRUE(closed);
  EXPECT_GE(s, 4.5);
  EXPECT_LT(s, 7.5);
  EXPECT_EQ(raw.find("200 OK"), std::string::npos);
  EXPECT_EQ(RawStatus(raw), 408) << raw.substr(0, 300);
  ExpectServing();
}

// Requests one after the other on one connection; the responses, until the
// server closes it.
std::vector<std::string> Sequential(int port, int requests) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::vector<std::string> answers;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    return answers;
  const std::string req = "GET /healthz HTTP/1.1\r\nHost: localhost\r\n\r\n";
  for (int i = 0; i < requests; ++i) {
    if (send(fd, req.data(), req.size(), MSG_NOSIGNAL) < 0) break;
    std::string out;
    char buf[4096];
    ssize_t n = 0;
    while (!CompleteResponse(out) && (n = recv(fd, buf, sizeof buf, 0)) > 0)
      out.append(buf, n);
    if (!CompleteResponse(out)) break;
    answers.push_back(out);
  }
  close(fd);
  return answers;
}

TEST_F(HardeningTest, KeepAliveIsLimitedInRequestsAndIdleTime) {
  const std::vector<std::string> answers = Sequential(server_->port(), 1005);
  ASSERT_EQ(answers.size(), 1000u);
  EXPECT_NE(answers.back().find("Connection: close"), std::string::npos)
      << answers.back();
  EXPECT_EQ(answers.front().find("Connection: close"), std::string::npos);
  // An idle kept-alive connection is closed after the keep-alive timeout (2 s).
  const auto t0 = Clock::now();
  bool closed = false;
  const std::string raw = RawExchange(
      server_->port(), "GET /healthz HTTP/1.1\r\nHost: localhost\r\n\r\n",
      milliseconds(6000), &closed, /*first_only=*/false);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(RawStatus(raw), 200);
  EXPECT_TRUE(closed);
  EXPECT_GE(s, 1.5);
  EXPECT_LT(s, 4.0);
}

TEST_F(HardeningTest, ConnectionThreadsAreBounded) {
  // The pool's threads start after the "dashboard at" line; once a request
  // is answered they all run (under ThreadSanitizer that takes ~0.3 s).
  ExpectServing();
  const long threads_before = ProcStatus(server_->pid(), "Threads");
  std::vector<std::thread> idle;
  for (int i = 0; i < 40; ++i) {
    idle.emplace_back([&] {
      RawExchange(server_->port(), "", milliseconds(1500), nullptr, false);
    });
  }
  std::this_thread::sleep_for(milliseconds(700));
  const long threads_during = ProcStatus(server_->pid(), "Threads");
  for (auto& t : idle) t.join();
  EXPECT_EQ(threads_during, threads_before) << "a thread per connection";
  // Once the idle connections are gone, requests are served again.
  const auto t0 = Clock::now();
  ExpectServing();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 4.0);
}

TEST_F(HardeningTest, ClientAddressComesFromTheSocketOnly) {
  const std::string raw = RawExchange(
      server_->port(),
      "GET /healthz?probe=addr HTTP/1.1\r\nHost: localhost\r\nREMOTE_ADDR: "
      "6.6.6.6\r\nX-Forwarded-For: "
      "6.6.6.6\r\nX-Real-IP: 6.6.6.6\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(RawStatus(raw), 200);
  std::this_thread::sleep_for(milliseconds(100));
  const std::string log = server_->Log();
  EXPECT_NE(log.find("http 127.0.0.1 \"GET /healthz?probe=addr\" 200"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("6.6.6.6"), std::string::npos);
}

TEST_F(HardeningTest, SigtermStopsWithin5sAndTheStudyResumes) {
  auto cli = server_->Client();
  // ~3 s of work on two workers (as long under a sanitizer's slowdown).
  const int iterations = 1500 / kSlowdown;
  const json body = {
      {"algorithms", {"TKED"}}, {"mpr", {0.5}}, {"iterations", iterations}};
  auto res = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_EQ(res->status, 201);
  const int64_t id = json::parse(res->body)["id"];
  std::this_thread::sleep_for(milliseconds(300));
  // ~3 s of work on two workers: the signal must catch the study running.
  ASSERT_EQ(
      json::parse(cli->Get(("/api/v1/studies/" + std::to_string(id)).c_str())
                      ->body)["status"],
      "running");
  milliseconds took{};
  EXPECT_EQ(server_->Stop(&took), 0) << server_->Log();
  EXPECT_LT(took.count(), 5000);
  const std::string log = server_->Log();
  EXPECT_NE(log.find("got SIGTERM, shutting down"), std::string::npos);
  EXPECT_NE(log.find("platoonlab: stopped"), std::string::npos);
  ASSERT_TRUE(server_->Start());
  json done = WaitForStudy(*server_->Client(), id);
  EXPECT_EQ(done["status"], "successful");
  EXPECT_EQ(done["iterations_done"], iterations);
  EXPECT_NE(server_->Log().find("study " + std::to_string(id) + " resumed"),
            std::string::npos);
}

}  // namespace
}  // namespace platoonlab::testing
