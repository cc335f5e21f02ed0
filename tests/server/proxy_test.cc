// The hostile suite through the real front door: deploy/nginx/platoonlab.conf
// itself (ports, a throwaway certificate and log paths swapped in), run by
// Debian's nginx as a process in front of a `platoonlab serve
// --trust-proxy 127.0.0.1`. nginx answers some cases itself (400, 413, 414,
// its 494 shown as 400) with HTML bodies; the rest must reach the service and
// get its problem+json answers, and nothing may be smuggled past either.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "hostile_clients.h"
#include "server_process.h"

namespace platoonlab::testing {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

const char* kNginx = "/usr/sbin/nginx";

int CountOf(const std::string& hay, const std::string& needle) {
  int n = 0;
  for (auto at = hay.find(needle); at != std::string::npos;
       at = hay.find(needle, at + 1))
    ++n;
  return n;
}

// Replaces the one occurrence of `from` (a failure if there is none: the
// deployed file changed shape and this test must follow it).
void Swap(std::string* text, const std::string& from, const std::string& to) {
  const auto at = text->find(from);
  ASSERT_NE(at, std::string::npos) << "'" << from << "' not in the config";
  text->replace(at, from.size(), to);
  ASSERT_EQ(text->find(from, at + to.size()), std::string::npos)
      << "'" << from << "' twice in the config";
}

class Nginx {
 public:
  explicit Nginx(std::string dir) : dir_(std::move(dir)) {}
  ~Nginx() { Stop(); }

  // Writes dir/nginx.conf: a main block around the deployed site file.
  void Configure(int backend_port) {
    https_port_ = FreePort();
    http_port_ = FreePort();
    // The workers (nobody, when run as root) need to reach the temp paths.
    chmod(dir_.c_str(), 0755);
    std::string site = ReadFile(std::string(PLATOONLAB_SOURCE_DIR) +
                                "/deploy/nginx/platoonlab.conf");
    ASSERT_FALSE(site.empty());
    Swap(&site, "server 127.0.0.1:8080;",
         "server 127.0.0.1:" + std::to_string(backend_port) + ";");
    Swap(&site, "listen 443 ssl http2;",
         "listen 127.0.0.1:" + std::to_string(https_port_) + " ssl http2;");
    Swap(&site, "listen [::]:443 ssl http2;", "");
    Swap(&site, "listen 80;",
         "listen 127.0.0.1:" + std::to_string(http_port_) + ";");
    Swap(&site, "listen [::]:80;", "");
    Swap(&site, "/etc/ssl/certs/platoonlab.crt", dir_ + "/cert.pem");
    Swap(&site, "/etc/ssl/private/platoonlab.key", dir_ + "/key.pem");
    Swap(&site, "/var/log/nginx/platoonlab.access.log", dir_ + "/access.log");
    Swap(&site, "/var/log/nginx/platoonlab.error.log", dir_ + "/error.log");
    const std::string cert_cmd =
        "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 "
        "-nodes -days 1 -subj /CN=localhost -keyout '" +
        dir_ + "/key.pem' -out '" + dir_ + "/cert.pem' >/dev/null 2>&1";
    ASSERT_EQ(std::system(cert_cmd.c_str()), 0) << "openssl req failed";
    const std::string main_conf =
        "pid " + dir_ + "/nginx.pid;\nworker_processes 1;\n" +
        "events { worker_connections 2048; }\n" + "http {\n" +
        "include /etc/nginx/mime.types;\n" + "access_log " + dir_ +
        "/access.log;\n" + "client_body_temp_path " + dir_ +
        "/body;\nproxy_temp_path " + dir_ + "/proxy;\nfastcgi_temp_path " +
        dir_ + "/fastcgi;\nuwsgi_temp_path " + dir_ +
        "/uwsgi;\nscgi_temp_path " + dir_ + "/scgi;\n" + site + "\n}\n";
    std::ofstream(dir_ + "/nginx.conf") << main_conf;
  }

  // nginx -t: its exit status and output.
  int Test(std::string* output) {
    const std::string cmd = std::string(kNginx) + " -t -p '" + dir_ +
                            "/' -e '" + dir_ + "/error.log' -c '" + dir_ +
                            "/nginx.conf' 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[4096];
    size_t n;
    output->clear();
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) output->append(buf, n);
    const int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  bool Start() {
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      const int fd = open((dir_ + "/nginx.out").c_str(),
                          O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      const std::string prefix = dir_ + "/", conf = dir_ + "/nginx.conf",
                        log = dir_ + "/error.log";
      execl(kNginx, kNginx, "-p", prefix.c_str(), "-e", log.c_str(), "-c",
            conf.c_str(), "-g", "daemon off;", nullptr);
      _exit(127);
    }
    const auto until = Clock::now() + std::chrono::seconds(10);
    while (Clock::now() < until) {
      if (ClientConn::Open(https(), "127.0.0.1")) return true;
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(milliseconds(50));
    }
    return false;
  }

  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);  // fast shutdown
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  Target https() const { return {https_port_, true}; }
  Target http() const { return {http_port_, false}; }
  std::string ErrorLog() const { return ReadFile(dir_ + "/error.log"); }

 private:
  std::string dir_;
  int https_port_ = 0, http_port_ = 0;
  pid_t pid_ = -1;
};

class ProxyTest : public ::testing::Test {
 protected:
  // Before the server starts (another web folder ...).
  virtual void Prepare(ServerProcess*) {}
  void SetUp() override {
    server_ = std::make_unique<ServerProcess>(
        server_dir_.path(),
        std::vector<std::string>{"--trust-proxy", "127.0.0.1"});
    Prepare(server_.get());
    ASSERT_TRUE(server_->Start()) << server_->Log();
    nginx_ = std::make_unique<Nginx>(nginx_dir_.path());
    nginx_->Configure(server_->port());
    std::string out;
    ASSERT_EQ(nginx_->Test(&out), 0) << out;
    ASSERT_NE(out.find("test is successful"), std::string::npos) << out;
    ASSERT_TRUE(nginx_->Start()) << nginx_->ErrorLog();
  }
  std::string Get(const std::string& target_and_headers) {
    return Exchange(nginx_->https(),
                    "GET " + target_and_headers +
                        "Host: localhost\r\nConnection: close\r\n\r\n",
                    milliseconds(5000));
  }
  TempDir server_dir_, nginx_dir_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<Nginx> nginx_;
};

TEST_F(ProxyTest, TheDeployedConfigServesHttpsAndHttp2) {
  std::string raw = Get("/healthz HTTP/1.1\r\n");
  EXPECT_EQ(RawStatus(raw), 200) << raw.substr(0, 300);
  // HTTP/2 is offered (ALPN), HTTP/1.1 still spoken.
  auto h2 = ClientConn::Open(nginx_->https(), "127.0.0.1", "h2");
  ASSERT_TRUE(h2);
  EXPECT_EQ(h2->Alpn(), "h2");
  // Plain HTTP only redirects.
  raw = Exchange(nginx_->http(),
                 "GET /healthz HTTP/1.1\r\nHost: localhost\r\n\r\n",
                 milliseconds(3000));
  EXPECT_EQ(RawStatus(raw), 301);
  EXPECT_NE(raw.find("Location: https://localhost/healthz"), std::string::npos);
  // The client the service sees is nginx's peer, never a client's own
  // X-Forwarded-For; tokens are required.
  raw = Exchange(nginx_->https(),
                 "GET /healthz?who HTTP/1.1\r\nHost: localhost\r\n"
                 "X-Forwarded-For: 6.6.6.6\r\nConnection: close\r\n\r\n",
                 milliseconds(3000), nullptr, true, "127.0.0.2");
  EXPECT_EQ(RawStatus(raw), 200);
  raw = Get("/api/v1/studies HTTP/1.1\r\n");
  EXPECT_EQ(RawStatus(raw), 401) << raw.substr(0, 300);
  std::this_thread::sleep_for(milliseconds(100));
  const std::string log = server_->Log();
  EXPECT_NE(log.find("http 127.0.0.2 \"GET /healthz?who\" 200"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("6.6.6.6"), std::string::npos);
  // Answers come compressed by the service, through nginx.
  raw =
      Get("/api/v1/openapi.json HTTP/1.1\r\nAccept-Encoding: gzip, "
          "deflate, br\r\n");
  EXPECT_EQ(RawStatus(raw), 200);
  EXPECT_NE(raw.find("Content-Encoding: gzip"), std::string::npos)
      << raw.substr(0, 400);
}

TEST_F(ProxyTest, HostileRequestsThroughTheProxy) {
  const std::string css = ReadFile(WebDir() + "/css/app.css");
  // Ranges: one honoured, more give the whole entity, never more.
  std::string many = "/css/app.css HTTP/1.1\r\nRange: bytes=0-";
  for (int i = 1; i < 100; ++i) many += ",0-";
  std::string raw = Get(many + "\r\n");
  EXPECT_EQ(RawStatus(raw), 200) << raw.substr(0, 300);
  EXPECT_EQ(RawBody(raw), css);
  raw = Get("/css/app.css HTTP/1.1\r\nRange: bytes=5-14\r\n");
  EXPECT_EQ(RawStatus(raw), 206) << raw.substr(0, 300);
  EXPECT_EQ(RawBody(raw), css.substr(5, 10));

  struct Case {
    const char* name;
    std::string request;
    std::vector<int> statuses;  // nginx's own, or the service's
  };
  const std::string post =
      "POST /api/v1/studies HTTP/1.1\r\nHost: localhost\r\nContent-Type: "
      "application/json\r\n";
  const std::string smuggled =
      "GET /healthz?smuggled=1 HTTP/1.1\r\nHost: localhost\r\n\r\n";
  std::string fields = "GET /healthz HTTP/1.1\r\nHost: localhost\r\n";
  for (int i = 0; i < 150; ++i) fields += "X-" + std::to_string(i) + ": 1\r\n";
  std::string wide = "GET /healthz HTTP/1.1\r\nHost: localhost\r\n";
  for (int i = 0; i < 16; ++i)
    wide +=
        "X-Pad-" + std::to_string(i) + ": " + std::string(4000, 'p') + "\r\n";
  std::string chunked = post + "Transfer-Encoding: chunked\r\n\r\n";
  const std::string chunk(64 * 1024, 'a');
  for (int i = 0; i < 80; ++i) chunked += "10000\r\n" + chunk + "\r\n";
  const std::vector<Case> cases = {
      {"a 100 kB header line",
       "GET /healthz HTTP/1.1\r\nHost: localhost\r\nX-Big: " +
           std::string(100000, 'a') + "\r\n\r\n",
       {400}},
      {"64 kB of header fields", wide + "\r\n", {400, 431}},
      {"150 header fields", fields + "\r\n", {431}},
      {"a 10 kB request target",
       "GET /" + std::string(10000, 'u') +
           " HTTP/1.1\r\nHost: localhost\r\n\r\n",
       {414}},
      {"a body above 1 MiB announced",
       post + "Content-Length: 2097152\r\n\r\n",
       {413}},
      {"a body above 1 MiB sent",
       post + "Content-Length: 1572864\r\n\r\n" + std::string(1572864, 'x'),
       {413}},
      {"5 MiB chunked", chunked + "0\r\n\r\n", {413}},
      {"a compressed body",
       post + "Content-Encoding: gzip\r\nContent-Length: 4\r\n\r\nabcd",
       {415}},
      {"chunked with a length, smuggling",
       post +
           "Content-Length: 4\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n" +
           smuggled,
       {400, 411}},
      {"two lengths, smuggling",
       post + "Content-Length: 0\r\nContent-Length: 48\r\n\r\n" + smuggled,
       {400}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    bool closed = false;
    raw = Exchange(nginx_->https(), c.request, milliseconds(5000), &closed,
                   /*first_only=*/true);
    const int status = RawStatus(raw);
    std::printf("[ through nginx ] %s: %d\n", c.name, status);
    EXPECT_NE(std::find(c.statuses.begin(), c.statuses.end(), status),
              c.statuses.end())
        << raw.substr(0, 400);
    EXPECT_LE(CountOf(raw, "HTTP/1.1 "), 1) << raw.substr(0, 400);
  }
  // A POST with a token-less valid length reaches the service (401), and a
  // normal request still works.
  raw = Exchange(nginx_->https(), post + "Content-Length: 2\r\n\r\n{}",
                 milliseconds(3000));
  EXPECT_EQ(RawStatus(raw), 401) << raw.substr(0, 300);
  std::this_thread::sleep_for(milliseconds(200));
  EXPECT_EQ(server_->Log().find("smuggled"), std::string::npos)
      << server_->Log();
  raw = Get("/healthz HTTP/1.1\r\n");
  EXPECT_EQ(RawStatus(raw), 200);
}

TEST_F(ProxyTest, SlowClientsThroughTheProxy) {
  Tricklers slow(nginx_->https(), "127.0.0.1", 200, milliseconds(1000));
  ASSERT_EQ(slow.opened(), 200);
  std::this_thread::sleep_for(milliseconds(500));
  const ProbeStats probes =
      Probe(nginx_->https(), "127.0.0.2", 50, milliseconds(40));
  std::printf(
      "[ slow clients ] through nginx: 50 probes from 127.0.0.2 while 200 "
      "TLS connections trickle: p50 %.1f ms, p99 %.1f ms, max %.1f ms, "
      "failed %d\n",
      probes.p50_ms, probes.p99_ms, probes.max_ms, probes.failed);
  EXPECT_EQ(probes.failed, 0);
  EXPECT_LT(probes.p99_ms, kProbeP99BoundMs);
  // client_header_timeout 10s closes them all.
  std::this_thread::sleep_until(slow.all_open() + milliseconds(12500));
  const auto closed = slow.Stop();
  EXPECT_EQ(closed.size(), 200u);
  for (const auto& c : closed) EXPECT_GT(c.after_s, 8.5);
  // None of them reached the service.
  EXPECT_EQ(server_->Log().find("408"), std::string::npos);
}

// The web folder with an 8 MiB data file besides the dashboard's index.
class ProxyHeldConnectionsTest : public ProxyTest {
 protected:
  void Prepare(ServerProcess* server) override {
    const std::string web = web_dir_.path();
    std::ofstream(web + "/index.html") << "<!doctype html><title>t</title>\n";
    std::ofstream(web + "/data.bin").close();
    std::filesystem::resize_file(web + "/data.bin", 8u << 20);
    server->set_web(web);
  }
  TempDir web_dir_;
};

TEST_F(ProxyHeldConnectionsTest, IdleAndNonReadingClientsThroughTheProxy) {
  // 300 kept-alive TLS connections from 30 addresses, a request each every
  // 1.5 s, and 36 clients on 3 addresses that never read an 8 MiB answer:
  // nginx holds both (a socket each; the answers go to its buffers), so the
  // service's threads stay free.
  KeepAlivers idle(nginx_->https(), LoopbackAddresses(3, 30), 300,
                   milliseconds(1500));
  ASSERT_EQ(idle.opened(), 300);
  auto stuck =
      NonReaders(nginx_->https(), LoopbackAddresses(4, 3), 36, "/data.bin");
  ASSERT_EQ(stuck.size(), 36u);
  std::this_thread::sleep_for(milliseconds(300));
  const ProbeStats probes =
      Probe(nginx_->https(), "127.0.0.2", 40, milliseconds(50));
  std::printf(
      "[ held connections ] through nginx: 40 probes from 127.0.0.2 beside 300 "
      "kept-alive TLS connections and 36 non-readers: p50 %.1f ms, p99 %.1f "
      "ms, max %.1f ms, failed %d\n",
      probes.p50_ms, probes.p99_ms, probes.max_ms, probes.failed);
  EXPECT_EQ(probes.failed, 0);
  EXPECT_LT(probes.p99_ms, kProbeP99BoundMs);
  milliseconds took{};
  EXPECT_EQ(server_->Stop(&took), 0) << server_->Log();
  EXPECT_LT(took.count(), 5000);
  const KeepAlivers::Counts counts = idle.Stop();
  EXPECT_GE(counts.answers, 300);
}

}  // namespace
}  // namespace platoonlab::testing
