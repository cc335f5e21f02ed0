// Bounded work per request against a real server: JSON nesting is refused
// before anything walks the document, /trajectory is bounded, computed off
// the HTTP threads with a bounded concurrency and its ETag checked first, the
// summary cache is bounded in bytes; a Host that is not loopback is refused
// with auth off, /metrics can need a token, and a 500 shows only a request id.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <future>
#include <thread>

#include "server_process.h"
#include "study/cost_model.h"

namespace platoonlab::testing {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kJson = "application/json";

std::string PostRaw(int port, const std::string& body) {
  return RawExchange(port,
                     "POST /api/v1/studies HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                     "Content-Type: application/json\r\nContent-Length: " +
                         std::to_string(body.size()) +
                         "\r\nConnection: close\r\n\r\n" + body);
}

TEST(NestingTest, DeepDocumentsAreRefusedFlatAndTheServerLives) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  // 400000 levels (800 KB, within the body limit): refused by the pre-scan.
  for (const auto& [open, close] :
       {std::pair<std::string, std::string>{"[", "]"}, {"{\"a\":", "}"}}) {
    std::string deep;
    for (int i = 0; i < 100000; ++i) deep += open;
    deep += "1";
    for (int i = 0; i < 100000; ++i) deep += close;
    const std::string raw = PostRaw(server.port(), deep);
    ASSERT_EQ(RawStatus(raw), 400) << raw.substr(0, 300);
    const json p = json::parse(RawBody(raw));
    EXPECT_EQ(p["errors"][0]["field"], "body");
    EXPECT_NE(p["detail"].get<std::string>().find("deeper than 64"),
              std::string::npos);
    EXPECT_LT(RawBody(raw).size(), 600u);
  }
  // 63 levels inside a field (within the limit): the error quotes a flat
  // excerpt, never the value.
  std::string nested = "1";
  for (int i = 0; i < 62; ++i) nested = "[" + nested + "]";
  for (
      const std::string& body :
      {R"({"algorithms": )" + nested + R"(, "mpr": [0.5], "iterations": 1})",
       R"({"algorithms": ["SD"], "mpr": [0.5], "iterations": 1, "params": {"time.dt_s": )" +
           nested + "}}",
       R"({"algorithms": ["SD"], "mpr": )" + nested + R"(, "iterations": )" +
           nested + "}"}) {
    const std::string raw = PostRaw(server.port(), body);
    ASSERT_EQ(RawStatus(raw), 400) << raw;
    const std::string text = RawBody(raw);
    EXPECT_NE(text.find("an array of 1 element"), std::string::npos) << text;
    EXPECT_EQ(text.find("[[["), std::string::npos) << text;
  }
  // A long string value is cut in the message.
  const std::string long_name(500000, 'x');
  const std::string raw =
      PostRaw(server.port(), R"({"algorithms": [")" + long_name +
                                 R"("], "mpr": [0.5], "iterations": 1})");
  ASSERT_EQ(RawStatus(raw), 400);
  EXPECT_LT(RawBody(raw).size(), 2000u);
  EXPECT_TRUE(server.running());
  EXPECT_EQ(server.Client()->Get("/healthz")->status, 200);
}

// A study whose trajectories take a few seconds each (TKED, H = 1000 steps).
const json kSlowTrajectory = {
    {"algorithms", {"TKED"}},
    {"mpr", {1}},
    {"iterations", 1},
    {"params",
     {{"time.dt_s", 0.01}, {"time.t_max_s", 12}, {"tked.horizon_s", 10}}}};

TEST(TrajectoryBoundsTest, BoundedOffTheHttpThreadsAndEtagFirst) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  cli->set_read_timeout(60, 0);

  // Beyond the bound: 1e6 steps of 64 cars -> 422 pointing to platoonlab trace.
  auto r = cli->Post("/api/v1/studies",
                     json({{"algorithms", {"SD"}},
                           {"mpr", {0.5}},
                           {"iterations", 1},
                           {"params",
                            {{"time.dt_s", 0.001},
                             {"time.t_max_s", 1000},
                             {"platoon.n_vehicles", 64}}}})
                         .dump(),
                     kJson);
  ASSERT_EQ(r->status, 201) << r->body;
  const int64_t big = json::parse(r->body)["id"];
  r = cli->Get("/api/v1/studies/" + std::to_string(big) +
               "/trajectory?algorithm=SD&mpr=0.5&iteration=0");
  std::string why;
  ASSERT_TRUE(IsProblem(r, 422, &why)) << why;
  EXPECT_NE(r->body.find("platoonlab trace"), std::string::npos) << r->body;

  r = cli->Post("/api/v1/studies", kSlowTrajectory.dump(), kJson);
  ASSERT_EQ(r->status, 201) << r->body;
  const std::string path = "/api/v1/studies/" +
                           json::parse(r->body)["id"].dump() +
                           "/trajectory?algorithm=TKED&mpr=1&iteration=0";
  const auto t0 = Clock::now();
  r = cli->Get(path);
  const double one = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_EQ(r->status, 200);
  const std::string etag = r->get_header_value("ETag");
  ASSERT_FALSE(etag.empty());
  const std::string body = r->body;

  // Eight at once: 2 workers + 2 queued are admitted, the rest get 503 with
  // Retry-After; meanwhile other requests are answered at once (the HTTP
  // threads do not simulate), and If-None-Match is answered 304 without
  // waiting for a worker.
  std::vector<std::future<httplib::Result>> calls;
  for (int i = 0; i < 8; ++i) {
    calls.push_back(std::async(std::launch::async, [&] {
      auto c = server.Client();
      c->set_read_timeout(120, 0);
      return c->Get(path);
    }));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto t1 = Clock::now();
  auto health = server.Client()->Get("/healthz");
  httplib::Headers inm = {{"If-None-Match", etag}};
  auto cached = server.Client()->Get(path, inm);
  const double quick = std::chrono::duration<double>(Clock::now() - t1).count();
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(cached->status, 304);
  EXPECT_EQ(cached->get_header_value("ETag"), etag);
  EXPECT_LT(quick, 0.5 * one) << "one trajectory took " << one << " s";
  int ok = 0, busy = 0;
  for (auto& f : calls) {
    auto res = f.get();
    ASSERT_TRUE(res);
    if (res->status == 200) {
      ++ok;
      EXPECT_EQ(res->body, body);
    } else {
      EXPECT_TRUE(IsProblem(res, 503, &why)) << why;
      EXPECT_EQ(res->get_header_value("Retry-After"), "2");
      ++busy;
    }
  }
  std::printf("one trajectory %.2f s; of 8 at once %d answered, %d busy\n", one,
              ok, busy);
  EXPECT_GE(ok, 4);
  EXPECT_GE(busy, 1);
  EXPECT_EQ(ok + busy, 8);
}

TEST(SummaryCacheTest, BoundedInBytesWithLeastRecentlyUsedEviction) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--summary-cache-mib", "1"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  // 10000 energy bins x 3 points: each summary about 0.4 MiB.
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD};
  spec.mprs = {0.0, 0.5, 1.0};
  spec.iterations = 4;
  spec.params.stats.energy_bin_kj = 0.06;
  const int64_t bound = study::SummaryBytesBound(spec);
  std::vector<int64_t> ids;
  for (int i = 0; i < 4; ++i) {
    auto r = cli->Post("/api/v1/studies",
                       json({{"algorithms", {"SD"}},
                             {"mpr", {0, 0.5, 1}},
                             {"iterations", 4},
                             {"seed", i},
                             {"params", {{"stats.energy_bin_kj", 0.06}}}})
                           .dump(),
                       kJson);
    ASSERT_EQ(r->status, 201) << r->body;
    ids.push_back(json::parse(r->body)["id"]);
  }
  std::vector<std::string> first;
  for (int64_t id : ids) {
    ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
    auto s = cli->Get("/api/v1/studies/" + std::to_string(id) + "/summary");
    ASSERT_EQ(s->status, 200);
    EXPECT_LE(static_cast<int64_t>(s->body.size()), bound);
    EXPECT_GT(s->body.size(), 300000u);
    first.push_back(s->body);
  }
  auto metric = [&](const std::string& name) {
    const std::string text = cli->Get("/metrics")->body;
    const size_t at = text.find("\n" + name + " ");
    return at == std::string::npos
               ? -1.0
               : std::stod(text.substr(at + name.size() + 2));
  };
  EXPECT_LE(metric("platoonlab_summary_cache_bytes"), 1 << 20);
  EXPECT_GE(metric("platoonlab_summary_cache_evictions_total"), 2);
  // An evicted summary is rebuilt, byte for byte.
  auto again =
      cli->Get("/api/v1/studies/" + std::to_string(ids[0]) + "/summary");
  ASSERT_EQ(again->status, 200);
  EXPECT_EQ(again->body, first[0]);
}

TEST(HostTest, NonLoopbackHostIs421WithAuthOffAndUncheckedWithAuthOn) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto get = [&](int port, const std::string& host_line) {
    return RawExchange(port, "GET /api/v1/limits HTTP/1.1\r\n" + host_line +
                                 "Connection: close\r\n\r\n");
  };
  const std::string port = std::to_string(server.port());
  for (const std::string& host : std::vector<std::string>{
           "evil.example", "evil.example:" + port, "127.0.0.1.evil.example",
           "localhost.evil.example", "10.0.0.1:" + port, "[::2]:" + port,
           "127.0.0.256"}) {
    const std::string raw = get(server.port(), "Host: " + host + "\r\n");
    EXPECT_EQ(RawStatus(raw), 421) << host;
    EXPECT_NE(raw.find("application/problem+json"), std::string::npos);
  }
  for (const std::string& host : std::vector<std::string>{
           "localhost", "localhost:" + port, "LOCALHOST", "127.0.0.1:" + port,
           "127.1.2.3", "[::1]:" + port, "app.localhost:" + port}) {
    EXPECT_EQ(RawStatus(get(server.port(), "Host: " + host + "\r\n")), 200)
        << host;
  }
  // The dashboard is covered too (a rebound page reads it first).
  EXPECT_EQ(RawStatus(RawExchange(server.port(),
                                  "GET / HTTP/1.1\r\nHost: evil.example\r\n"
                                  "Connection: close\r\n\r\n")),
            421);
  server.Stop();

  // Auth on: the token decides, whatever the Host.
  TempDir dir2;
  ServerProcess guarded(dir2.path(), {"--auth", "on", "--metrics-auth"});
  std::string out;
  ASSERT_EQ(RunCli("token create --db " + guarded.db() + " --user u", &out), 0);
  while (!out.empty() && out.back() == '\n') out.pop_back();
  const std::string token = out.substr(out.rfind('\n') + 1);
  ASSERT_TRUE(guarded.Start()) << guarded.Log();
  EXPECT_EQ(RawStatus(get(guarded.port(), "Host: evil.example\r\n")), 401);
  EXPECT_EQ(RawStatus(get(guarded.port(),
                          "Host: evil.example\r\nAuthorization: Bearer " +
                              token + "\r\n")),
            200);
  // --metrics-auth: /metrics needs a token like the API.
  std::string why;
  EXPECT_TRUE(IsProblem(guarded.Client()->Get("/metrics"), 401, &why)) << why;
  auto m = guarded.Client(token)->Get("/metrics");
  EXPECT_EQ(m->status, 200);
  EXPECT_NE(m->body.find("platoonlab_queue_depth"), std::string::npos);
  EXPECT_EQ(guarded.Client()->Get("/healthz")->status, 200);
}

TEST(InternalErrorTest, A500ShowsOnlyARequestIdThatTheLogExplains) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  auto r = cli->Post("/api/v1/studies",
                     R"({"algorithms": ["SD"], "mpr": [0.5], "iterations": 1})",
                     kJson);
  ASSERT_EQ(r->status, 201);
  const int64_t id = json::parse(r->body)["id"];
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
  server.Stop();
  // A stored study whose configuration no longer reads (a damaged row).
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(server.db().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "UPDATE studies SET config_json = "
                         "'{\"time.dt_s\": \"secret-internal-text\"}'",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  ASSERT_TRUE(server.Start()) << server.Log();
  cli = server.Client();
  r = cli->Get("/api/v1/studies/" + std::to_string(id) + "/summary");
  std::string why;
  ASSERT_TRUE(IsProblem(r, 500, &why)) << why;
  const std::string request_id = r->get_header_value("X-Request-Id");
  ASSERT_FALSE(request_id.empty());
  const json p = json::parse(r->body);
  EXPECT_EQ(p["request_id"], request_id);
  EXPECT_EQ(r->body.find("secret-internal-text"), std::string::npos) << r->body;
  EXPECT_EQ(r->body.find("time.dt_s"), std::string::npos) << r->body;
  const std::string log = server.Log();
  const size_t at = log.find("request " + request_id);
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_NE(log.find("time.dt_s", at), std::string::npos) << log.substr(at);
  // Every answer carries an id, and ids differ.
  EXPECT_NE(cli->Get("/healthz")->get_header_value("X-Request-Id"),
            cli->Get("/healthz")->get_header_value("X-Request-Id"));
}

}  // namespace
}  // namespace platoonlab::testing
