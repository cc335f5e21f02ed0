// Hostile clients, round two, against the embedded server: connections that
// wait between requests or never read their answer hold no thread, a large
// static file is streamed with bounded memory, dotfiles are not published,
// framing per RFC 9112, failed authentication is rate-limited per address,
// and the log takes neither raw control bytes nor secrets from a query.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "hostile_clients.h"
#include "server_process.h"

namespace platoonlab::testing {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr uint64_t kBigFileBytes = 200ull << 20;

// The peak resident set of process `pid` [KiB] (VmHWM).
long PeakRssKib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

class HostileHttpTest : public ::testing::Test {
 protected:
  // A web folder of its own: index.html, a 200 MB sparse data file, dotfiles.
  void SetUp() override {
    web_ = dir_.File("web");
    fs::create_directories(web_ + "/sub");
    fs::create_directories(web_ + "/.git");
    WriteFile(web_ + "/index.html", "<!doctype html><title>t</title>\n");
    WriteFile(web_ + "/sub/page.txt", "a page\n");
    WriteFile(web_ + "/.gitignore", "build/\n");
    WriteFile(web_ + "/.git/config", "[core]\n");
    WriteFile(web_ + "/sub/.env", "PASSWORD=x\n");
    WriteFile(dir_.File("outside.txt"), "outside\n");
    fs::create_symlink(".gitignore", web_ + "/ignore-link.txt");
    fs::create_symlink("../outside.txt", web_ + "/outside-link.txt");
    std::ofstream(web_ + "/big.bin").close();
    fs::resize_file(web_ + "/big.bin", kBigFileBytes);  // sparse
  }
  void StartServer(std::vector<std::string> args = {}) {
    server_ = std::make_unique<ServerProcess>(dir_.path(), std::move(args));
    server_->set_web(web_);
    ASSERT_TRUE(server_->Start()) << server_->Log();
    target_.port = server_->port();
  }
  std::string Raw(const std::string& request,
                  const std::string& source = "127.0.0.1") {
    return Exchange(target_, request, milliseconds(3000), nullptr, true,
                    source);
  }
  TempDir dir_;
  std::string web_;
  std::unique_ptr<ServerProcess> server_;
  Target target_;
};

TEST_F(HostileHttpTest, IdleAndNonReadingClientsHoldNoThread) {
  StartServer();
  auto limits = server_->Client()->Get("/api/v1/limits");
  ASSERT_TRUE(limits);
  const json l = json::parse(limits->body);
  EXPECT_GE(l.value("max_idle_connections", 0), 300) << limits->body;
  // 300 keep-alive connections from 30 addresses, one request each every
  // 1.5 s (the keep-alive timeout is 2 s), and 36 clients on 3 addresses
  // that ask for a 200 MB file with a 4 KiB window and never read.
  KeepAlivers idle(target_, LoopbackAddresses(1, 30), 300, milliseconds(1500));
  ASSERT_EQ(idle.opened(), 300);
  std::this_thread::sleep_for(milliseconds(300));
  auto stuck = NonReaders(target_, LoopbackAddresses(2, 3), 36, "/big.bin");
  const auto opened = Clock::now();
  ASSERT_EQ(stuck.size(), 36u);
  const ProbeStats probes = Probe(target_, "127.0.0.2", 40, milliseconds(50));
  std::printf(
      "[ held connections ] 40 probes from 127.0.0.2 beside 300 keep-alive "
      "connections and 36 non-readers: p50 %.1f ms, p99 %.1f ms, max %.1f ms, "
      "failed %d\n",
      probes.p50_ms, probes.p99_ms, probes.max_ms, probes.failed);
  EXPECT_EQ(probes.failed, 0);
  EXPECT_LT(probes.p99_ms, kProbeP99BoundMs);
  // The lagging readers are cut off (reset) by the rate floor (16 KiB/s over
  // 2 s), or at once when half the threads serve lagging readers already;
  // well before the 5 s write timeout either way. At 3 s they start to read:
  // what is left is the little their socket held, then the end.
  std::this_thread::sleep_until(opened + milliseconds(3000));
  int cut = 0;
  std::vector<bool> done(stuck.size(), false);
  std::vector<char> scratch(1 << 16);
  // A byte from each: a connection the server has dropped answers it with a
  // reset (a reset sent into a closed window may have been ignored).
  for (auto& c : stuck) send(c->fd(), "\r\n", 2, MSG_NOSIGNAL | MSG_DONTWAIT);
  const auto drain_until = Clock::now() + milliseconds(3000);
  while (Clock::now() < drain_until && cut < static_cast<int>(stuck.size())) {
    for (size_t i = 0; i < stuck.size(); ++i) {
      if (done[i]) continue;
      const ssize_t n =
          recv(stuck[i]->fd(), scratch.data(), scratch.size(), MSG_DONTWAIT);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
        done[i] = true;
        ++cut;
      }
    }
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_EQ(cut, 36) << "non-reading clients still served after 3 s";
  // SIGTERM with the keep-alive connections still open and a new round of
  // non-readers.
  auto again = NonReaders(target_, LoopbackAddresses(2, 3), 12, "/big.bin");
  std::this_thread::sleep_for(milliseconds(200));
  milliseconds took{};
  EXPECT_EQ(server_->Stop(&took), 0) << server_->Log();
  EXPECT_LT(took.count(), 5000);
  const KeepAlivers::Counts counts = idle.Stop();
  EXPECT_GE(counts.answers, 300) << "every keep-alive connection was answered";
}

TEST_F(HostileHttpTest, BigStaticFileIsStreamedWithBoundedMemory) {
  StartServer();
  ASSERT_EQ(server_->Client()->Get("/")->status, 200);
  const long before = PeakRssKib(server_->pid());
  ASSERT_GT(before, 0);
  std::atomic<int> whole{0};
  std::vector<std::thread> clients;
  for (int i = 0; i < 8; ++i) {
    clients.emplace_back([&] {
      std::unique_ptr<ClientConn> c = ClientConn::Open(target_, "127.0.0.1");
      if (!c || !c->Send("GET /big.bin HTTP/1.1\r\nHost: localhost\r\n"
                         "Connection: close\r\n\r\n"))
        return;
      std::vector<char> buf(1 << 20);
      std::string head;
      uint64_t body = 0;
      bool in_head = true;
      const auto until = Clock::now() + std::chrono::seconds(60);
      while (Clock::now() < until) {
        const ssize_t n = recv(c->fd(), buf.data(), buf.size(), 0);
        if (n < 0 && errno == EAGAIN) continue;
        if (n <= 0) break;
        if (in_head) {
          head.append(buf.data(), static_cast<size_t>(n));
          const size_t end = head.find("\r\n\r\n");
          if (end == std::string::npos) continue;
          in_head = false;
          body += head.size() - end - 4;
        } else {
          body += static_cast<uint64_t>(n);
        }
      }
      if (RawStatus(head) == 200 && body == kBigFileBytes) ++whole;
    });
  }
  for (auto& t : clients) t.join();
  const long after = PeakRssKib(server_->pid());
  std::printf(
      "[ big static file ] 8 parallel GETs of a 200 MB file: peak RSS %ld -> "
      "%ld KiB (+%ld MiB)\n",
      before, after, (after - before) / 1024);
  EXPECT_EQ(whole.load(), 8);
  if (!kThreadSanitizer) {
    EXPECT_LT(after - before, 100L << 10);
  }

  // A range of it, its ETag, and a conditional GET.
  auto cli = server_->Client();
  auto part = cli->Get("/big.bin", {{"Range", "bytes=100000000-100000009"}});
  ASSERT_TRUE(part);
  EXPECT_EQ(part->status, 206);
  EXPECT_EQ(part->body, std::string(10, '\0'));
  EXPECT_EQ(part->get_header_value("Content-Range"),
            "bytes 100000000-100000009/" + std::to_string(kBigFileBytes));
  const std::string etag = part->get_header_value("ETag");
  ASSERT_FALSE(etag.empty());
  auto same = cli->Get("/big.bin", {{"If-None-Match", etag}});
  ASSERT_TRUE(same);
  EXPECT_EQ(same->status, 304);
  auto tail = cli->Get("/big.bin", {{"Range", "bytes=-5"}});
  ASSERT_TRUE(tail);
  EXPECT_EQ(tail->status, 206);
  EXPECT_EQ(tail->body.size(), 5u);
  auto past = cli->Get("/big.bin", {{"Range", "bytes=300000000-"}});
  ASSERT_TRUE(past);
  EXPECT_EQ(past->status, 416);
}

TEST_F(HostileHttpTest, DotfilesAndLinksOutAreNotPublished) {
  StartServer();
  auto cli = server_->Client();
  EXPECT_EQ(cli->Get("/sub/page.txt")->status, 200);
  for (const char* path : {"/.gitignore", "/.git/config", "/sub/.env", "/.git/",
                           "/ignore-link.txt", "/outside-link.txt",
                           "/%2egitignore", "/sub/%2Eenv"}) {
    auto res = cli->Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 404) << path << ": " << res->body.substr(0, 80);
  }
}

TEST_F(HostileHttpTest, FramingPerRfc9112) {
  StartServer();
  // Two Host fields: 400, whichever comes first.
  std::string raw = Raw(
      "GET /healthz HTTP/1.1\r\nHost: localhost\r\nHost: evil.example\r\n\r\n");
  EXPECT_EQ(RawStatus(raw), 400) << raw;
  EXPECT_NE(RawBody(raw).find("Host"), std::string::npos) << raw;
  raw =
      Raw("GET /healthz HTTP/1.1\r\nHost: evil.example\r\nHost: "
          "localhost\r\n\r\n");
  EXPECT_EQ(RawStatus(raw), 400) << raw;
  // HTTP/1.1 without Host: 400; HTTP/1.0 may omit it.
  raw = Raw("GET /healthz HTTP/1.1\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(RawStatus(raw), 400) << raw;
  raw = Raw("GET /healthz HTTP/1.0\r\n\r\n");
  EXPECT_EQ(RawStatus(raw), 200) << raw;
  // A query value keeps its '=': owner "x=local" is not owner "local".
  auto cli = server_->Client();
  auto post =
      cli->Post("/api/v1/studies",
                R"({"algorithms": ["SD"], "mpr": [0.5], "iterations": 1})",
                "application/json");
  ASSERT_TRUE(post);
  ASSERT_EQ(post->status, 201) << post->body;
  auto mine = cli->Get("/api/v1/studies?owner=local");
  ASSERT_TRUE(mine);
  EXPECT_EQ(json::parse(mine->body)["studies"].size(), 1u);
  auto other = cli->Get("/api/v1/studies?owner=x=local");
  ASSERT_TRUE(other);
  EXPECT_EQ(json::parse(other->body)["studies"].size(), 0u) << other->body;
  auto status = cli->Get("/api/v1/studies?status=x=accepted");
  ASSERT_TRUE(status);
  EXPECT_EQ(status->status, 400) << status->body;
  EXPECT_NE(status->body.find("x=accepted"), std::string::npos) << status->body;
}

TEST_F(HostileHttpTest, FailedAuthenticationIsRateLimitedPerAddress) {
  StartServer({"--auth", "on"});
  std::string out;
  ASSERT_EQ(
      RunCli("token create --db " + server_->db() + " --user alice", &out), 0)
      << out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  const std::string token = out.substr(out.rfind('\n') + 1);
  auto get = [&](const std::string& bearer, const std::string& source) {
    return Raw(
        "GET /api/v1/studies HTTP/1.1\r\nHost: localhost\r\n"
        "Authorization: Bearer " +
            bearer + "\r\nConnection: close\r\n\r\n",
        source);
  };
  // The valid token has been used from this address before the burst.
  ASSERT_EQ(RawStatus(get(token, "127.0.0.3")), 200);
  int unauthorized = 0, throttled = 0;
  std::string retry_after;
  for (int i = 0; i < 60; ++i) {
    const std::string raw = get("wrong-" + std::to_string(i), "127.0.0.3");
    const int status = RawStatus(raw);
    if (status == 401) ++unauthorized;
    if (status == 429) {
      ++throttled;
      const size_t at = raw.find("Retry-After: ");
      if (at != std::string::npos)
        retry_after = raw.substr(at + 13, raw.find("\r\n", at) - at - 13);
    }
  }
  EXPECT_GE(unauthorized, 10);
  EXPECT_LE(unauthorized, 30);
  EXPECT_GE(throttled, 30);
  EXPECT_EQ(unauthorized + throttled, 60);
  ASSERT_FALSE(retry_after.empty());
  EXPECT_GE(std::stoi(retry_after), 1);
  // The valid token is not slowed, from this address or another.
  for (const char* source : {"127.0.0.3", "127.0.0.4"}) {
    const auto t0 = Clock::now();
    EXPECT_EQ(RawStatus(get(token, source)), 200) << source;
    EXPECT_LT(Clock::now() - t0, milliseconds(1000) * kSlowdown);
  }
  // Another address's wrong token is answered 401, not 429.
  EXPECT_EQ(RawStatus(get("wrong", "127.0.0.5")), 401);
}

TEST_F(HostileHttpTest, LogLinesHoldNoControlBytesNorSecrets) {
  StartServer();
  const std::vector<std::string> targets = {
      "/\x1b[2J\x1b]0;owned\x07?token=PLANTED-ONE",
      "/api/v1/studies?access_token=PLANTED-TWO&limit=1",
      "/a\rb\x7f\x9b?Password=PLANTED-THREE",
      "/healthz?x=1&api_key=PLANTED-FOUR",
      "/x\r\n1970-01-01T00:00:00Z platoonlab: forged line",
  };
  for (const std::string& t : targets) {
    Raw("GET " + t +
        " HTTP/1.1\r\nHost: localhost\r\nAuthorization: Bearer "
        "PLANTED-HEADER\r\nConnection: close\r\n\r\n");
  }
  Raw("GET /%1b%07%0d%0aforged HTTP/1.1\r\nHost: localhost\r\n\r\n");
  std::this_thread::sleep_for(milliseconds(200));
  const std::string log = server_->Log();
  for (size_t i = 0; i < log.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(log[i]);
    if (c == '\n') continue;
    ASSERT_FALSE(c < 0x20 || c == 0x7f)
        << "a raw control byte " << static_cast<int>(c) << " in the log at "
        << i << ": " << log.substr(i > 60 ? i - 60 : 0, 120);
  }
  for (const char* secret : {"PLANTED-ONE", "PLANTED-TWO", "PLANTED-THREE",
                             "PLANTED-FOUR", "PLANTED-HEADER"}) {
    EXPECT_EQ(log.find(secret), std::string::npos) << secret << "\n" << log;
  }
  EXPECT_NE(log.find("token=REDACTED"), std::string::npos) << log;
  EXPECT_NE(log.find("\\x1b[2J"), std::string::npos) << log;
  // Every line is one of the server's own.
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    EXPECT_NE(line.find("platoonlab: "), std::string::npos) << line;
    EXPECT_NE(line.rfind("1970-01-01", 0), 0u) << "a forged line: " << line;
  }
}

}  // namespace
}  // namespace platoonlab::testing
