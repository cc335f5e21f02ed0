// Admission by cost against a real server: what it accepts it finishes, what
// it cannot finish safely it refuses at POST with 422 (the figures named),
// and the corners of the parameter space either are refused or finish with
// the server's memory bounded. Studies stored under older, wider parameter
// ranges resume as they were accepted.
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "server_process.h"
#include "store/migrations.h"
#include "store/sqlite.h"
#include "store/study_store.h"
#include "study/clock.h"
#include "study/request_hash.h"
#include "study/study_row.h"

namespace platoonlab::testing {
namespace {

using Clock = std::chrono::steady_clock;

// Kilobytes of a /proc/<pid>/status field (VmHWM: the RSS high-water mark).
long ProcStatusKb(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field + ":", 0) == 0)
      return std::stol(line.substr(field.size() + 1));
  }
  return -1;
}

httplib::Result Post(httplib::Client& cli, const json& body) {
  return cli.Post("/api/v1/studies", body.dump(), "application/json");
}

TEST(AdmissionTest, BeyondTheCostLimitsIs422NamingParametersAndFigures) {
  TempDir dir;
  ServerProcess server(dir.path(),
                       {"--max-study-cost", "5e8", "--max-chunk-memory", "16",
                        "--max-study-iterations", "100000",
                        "--max-connections-per-address", "7"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();

  // GET /api/v1/limits lists every limit, the flags' values included.
  auto limits = cli->Get("/api/v1/limits");
  ASSERT_EQ(limits->status, 200);
  const json l = json::parse(limits->body);
  EXPECT_DOUBLE_EQ(l["max_study_cost"].get<double>(), 5e8);
  EXPECT_EQ(l["max_chunk_memory_bytes"], 16 << 20);
  EXPECT_EQ(l["max_study_iterations"], 100000);
  EXPECT_EQ(l["max_connections_per_address"], 7);
  for (const char* key :
       {"max_body_bytes", "max_header_bytes", "max_headers", "max_json_depth",
        "max_active_studies", "max_summary_bytes", "max_trajectory_cost",
        "max_trajectory_samples", "summary_cache_bytes", "trajectory_workers"})
    EXPECT_TRUE(l.contains(key)) << key;
  EXPECT_EQ(l["max_json_depth"], 64);
  const json openapi = json::parse(cli->Get("/api/v1/openapi.json")->body);
  auto schema_errors = ValidateSchema(openapi, SchemaRef("Limits"), l);
  EXPECT_TRUE(schema_errors.empty()) << schema_errors[0];

  // Cost: 1000 iterations x 11 cars x 600 steps x 11 points x SD = 7.3e7, x
  // 10 for 10000 iterations: beyond 5e8.
  auto r = Post(*cli, {{"algorithms", {"SD"}},
                       {"mpr", {{"from", 0}, {"to", 1}, {"step", 0.1}}},
                       {"iterations", 10000}});
  std::string why;
  ASSERT_TRUE(IsProblem(r, 422, &why)) << why << " " << r->body;
  json p = json::parse(r->body);
  ASSERT_EQ(p["limits"].size(), 1u);
  EXPECT_EQ(p["limits"][0]["limit"], "max_study_cost");
  EXPECT_DOUBLE_EQ(p["limits"][0]["allowed"].get<double>(), 5e8);
  EXPECT_DOUBLE_EQ(p["limits"][0]["predicted"].get<double>(),
                   10000.0 * 11 * 11 * 600);
  EXPECT_NE(p["detail"].get<std::string>().find("--max-study-cost"),
            std::string::npos);
  EXPECT_NE(p["errors"][0]["field"].get<std::string>().find("iterations"),
            std::string::npos);
  schema_errors = ValidateSchema(openapi, SchemaRef("Problem"), p);
  EXPECT_TRUE(schema_errors.empty()) << schema_errors[0];

  // Chunk memory: TKED's tables at H = 10 s / 1 ms = 10000 steps and 64 cars
  // (about 50 MiB per worker) above --max-chunk-memory 16.
  r = Post(*cli, {{"algorithms", {"TKED"}},
                  {"mpr", {1}},
                  {"iterations", 1},
                  {"params",
                   {{"time.dt_s", 0.001},
                    {"time.t_max_s", 1},
                    {"tked.horizon_s", 10},
                    {"platoon.n_vehicles", 64}}}});
  ASSERT_TRUE(IsProblem(r, 422, &why)) << why << " " << r->body;
  p = json::parse(r->body);
  bool memory = false;
  for (const json& v : p["limits"]) {
    if (v["limit"] == "max_chunk_memory") {
      memory = true;
      EXPECT_GT(v["predicted"].get<double>(), 32.0 * (1 << 20));
      EXPECT_NE(
          v["parameters"].get<std::string>().find("params.tked.horizon_s"),
          std::string::npos);
    }
  }
  EXPECT_TRUE(memory) << r->body;

  // Summary bound: 1001 MPR points x 10000 energy bins.
  r = Post(*cli, {{"algorithms", {"DB"}},
                  {"mpr", {{"from", 0}, {"to", 1}, {"step", 0.001}}},
                  {"iterations", 1},
                  {"params", {{"stats.energy_bin_kj", 0.06}}}});
  ASSERT_TRUE(IsProblem(r, 422, &why)) << why << " " << r->body;
  EXPECT_EQ(json::parse(r->body)["limits"][0]["limit"], "max_summary_bytes");

  // The per-user quotas keep answering 429 (here within the cost: 10 steps).
  r = Post(*cli, {{"algorithms", {"SD"}},
                  {"mpr", {0.5}},
                  {"iterations", 200000},
                  {"params", {{"time.t_max_s", 1}}}});
  EXPECT_TRUE(IsProblem(r, 429, &why)) << why << " " << r->body;

  // Nothing refused was stored; a study within the limits is accepted.
  auto list = cli->Get("/api/v1/studies");
  EXPECT_EQ(json::parse(list->body)["studies"].size(), 0u);
  r = Post(*cli, {{"algorithms", {"SD"}}, {"mpr", {0.5}}, {"iterations", 64}});
  EXPECT_EQ(r->status, 201) << r->body;
}

// The corners of the parameter space, a few iterations each; the server runs
// with --max-study-cost 3e8 (about 9 s of one core) so that no corner it
// accepts runs long. Each is refused at POST or finishes, and the server's
// RSS high-water mark stays under 512 MiB.
TEST(AdmissionTest, CornersAreRefusedOrFinishWithRssUnder512MiB) {
  TempDir dir;
  ServerProcess server(
      dir.path(), {"--max-study-cost", "3e8", "--max-active-studies", "100"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const json all_mpr = {{"from", 0}, {"to", 1}, {"step", 0.001}};
  struct Corner {
    const char* name;
    json body;
  };
  auto study = [](json algorithms, json mpr, int iterations, json params) {
    return json{{"algorithms", algorithms},
                {"mpr", mpr},
                {"iterations", iterations},
                {"params", params}};
  };
  const std::vector<Corner> corners = {
      {"smallest dt",
       study({"SD", "DB", "SMC"}, {0, 1}, 2, {{"time.dt_s", 0.001}})},
      {"longest t_max", study({"SD"}, {1}, 2, {{"time.t_max_s", 3600}})},
      {"most cars", study({"SD", "DB", "SMC"}, {0, 0.5, 1}, 4,
                          {{"platoon.n_vehicles", 64}})},
      {"longest horizon", study({"TKED"}, {0.5}, 2, {{"tked.horizon_s", 10}})},
      {"most blocks",
       study({"TKED"}, {1}, 1, {{"tked.horizon_s", 10}, {"tked.blocks", 50}})},
      {"most bins",
       study({"SD", "DB"}, {0, 0.5}, 4, {{"stats.energy_bin_kj", 0.06}})},
      {"most MPR points", study({"SD"}, all_mpr, 1, json::object())},
      {"most MPR points x algorithms",
       study({"DB", "SD", "SMC", "TKED"}, all_mpr, 1, json::object())},
      {"most bins x most MPR points",
       study({"SD"}, all_mpr, 1, {{"stats.energy_bin_kj", 0.06}})},
      {"smallest dt x longest t_max x most cars",
       study({"SD"}, {0.5}, 2,
             {{"time.dt_s", 0.001},
              {"time.t_max_s", 1000},
              {"platoon.n_vehicles", 64}})},
      {"longest HV delay at the smallest dt",
       study({"DB"}, {0}, 2,
             {{"time.dt_s", 0.001},
              {"hv.reaction", "delayed"},
              {"hv.reaction_time_s.mean", 10},
              {"hv.reaction_time_s.max", 10},
              {"platoon.n_vehicles", 64}})},
      {"TKED: smallest dt x longest horizon x most blocks x most cars",
       study({"TKED"}, {1}, 1,
             {{"time.dt_s", 0.001},
              {"tked.horizon_s", 10},
              {"tked.blocks", 50},
              {"platoon.n_vehicles", 64}})},
      {"TKED: most evaluations", study({"TKED"}, {0.5}, 8,
                                       {{"tked.max_evaluations", 100000},
                                        {"tked.xtol_rel", 1e-12},
                                        {"tked.ftol_rel", 0}})},
      {"most iterations", study({"SD"}, {0.5}, 10000000, json::object())},
      {"TKED: longest horizon at the smallest dt, 3 cars",
       study({"TKED"}, {1}, 1,
             {{"time.dt_s", 0.001},
              {"time.t_max_s", 1},
              {"tked.horizon_s", 10},
              {"tked.blocks", 1},
              {"platoon.n_vehicles", 3}})},
      {"TKED: longest horizon at the smallest dt, 11 cars",
       study({"TKED"}, {1}, 1,
             {{"time.dt_s", 0.001},
              {"time.t_max_s", 1},
              {"tked.horizon_s", 10},
              {"tked.blocks", 1}})},
  };
  const auto start = Clock::now();
  std::vector<std::pair<std::string, int64_t>> accepted;
  int refused = 0;
  for (const Corner& c : corners) {
    auto r = Post(*cli, c.body);
    ASSERT_TRUE(r) << c.name;
    if (r->status == 422 || r->status == 429) {
      std::string why;
      EXPECT_TRUE(IsProblem(r, r->status, &why)) << c.name << ": " << why;
      std::printf("corner '%s': refused %d\n", c.name, r->status);
      ++refused;
      continue;
    }
    ASSERT_EQ(r->status, 201) << c.name << ": " << r->body;
    accepted.emplace_back(c.name, json::parse(r->body)["id"].get<int64_t>());
  }
  for (const auto& [name, id] : accepted) {
    const json s = WaitForStudy(*cli, id, std::chrono::seconds(50));
    EXPECT_EQ(s["status"], "successful") << name << ": " << s.dump();
    auto summary =
        cli->Get("/api/v1/studies/" + std::to_string(id) + "/summary");
    ASSERT_TRUE(summary) << name;
    EXPECT_EQ(summary->status, 200) << name;
    // Its first iteration recomputed: answered, or refused with the pointer
    // to platoonlab trace.
    const json doc = json::parse(summary->body);
    const json first = doc["points"][0];
    auto t = cli->Get(
        "/api/v1/studies/" + std::to_string(id) +
        "/trajectory?algorithm=" + first["algorithm"].get<std::string>() +
        "&mpr=" + first["mpr"].dump() + "&iteration=0");
    ASSERT_TRUE(t) << name;
    EXPECT_TRUE(t->status == 200 ||
                (t->status == 422 &&
                 t->body.find("platoonlab trace") != std::string::npos))
        << name << ": " << t->status << " " << t->body.substr(0, 300);
    std::printf("corner '%s': finished, trajectory %d\n", name.c_str(),
                t->status);
  }
  const long hwm_kb = ProcStatusKb(server.pid(), "VmHWM");
  const double seconds =
      std::chrono::duration<double>(Clock::now() - start).count();
  std::printf(
      "corner test: %zu corners accepted and finished, %d refused, server "
      "VmHWM %.1f MiB, %.1f s\n",
      accepted.size(), refused, hwm_kb / 1024.0, seconds);
  EXPECT_GT(accepted.size(), 5u);
  EXPECT_GT(refused, 2);
  EXPECT_GT(hwm_kb, 0);
  EXPECT_LT(hwm_kb, 512 * 1024);
  EXPECT_TRUE(server.running());
}

// A study stored by the earlier code path, with a time step (0.5 ms) that
// today's range [1 ms, 1 s] refuses: the server resumes it with the
// configuration it was accepted with, and its idempotency key and request
// hash stay as stored.
TEST(AdmissionTest, AStudyStoredUnderAWiderRangeResumesAsAccepted) {
  TempDir dir;
  ServerProcess server(dir.path());
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD};
  spec.params = study::StudyDefaults(spec.algorithms);  // as a request's
  spec.mprs = {0.5};
  spec.iterations = 3;
  spec.params.time.dt_s = 0.0005;  // valid before, below today's 0.001
  spec.params.time.t_max_s = 1.0;  // 2000 steps: the cars are still moving
  const std::string hash = study::RequestHash(spec);
  int64_t id = 0;
  {
    store::Connection conn;
    ASSERT_TRUE(store::Connection::Open(server.db(), true, &conn).ok());
    ASSERT_TRUE(store::Migrate(conn).ok());
    store::StudyStore st(std::move(conn));
    store::Transaction tx(st.connection());
    ASSERT_TRUE(tx.Begin().ok());
    ASSERT_TRUE(
        st.InsertStudy(study::NewStudyRow(spec, "local", study::NowUtc()), &id)
            .ok());
    ASSERT_TRUE(
        st.InsertIdempotencyKey("local", "old-key", hash, id, study::NowUtc())
            .ok());
    ASSERT_TRUE(tx.Commit().ok());
  }
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const json s = WaitForStudy(*cli, id, std::chrono::seconds(30));
  ASSERT_EQ(s["status"], "successful") << s.dump() << server.Log();
  EXPECT_DOUBLE_EQ(s["config"]["time.dt_s"].get<double>(), 0.0005);
  auto page = cli->Get("/api/v1/studies/" + std::to_string(id) +
                       "/iterations?limit=10");
  ASSERT_EQ(page->status, 200);
  const json its = json::parse(page->body)["iterations"];
  ASSERT_EQ(its.size(), 3u);
  for (const json& it : its) EXPECT_EQ(it["steps"], 2000);  // 1 s / 0.5 ms
  // The key and the hash of the request are those it was accepted with.
  {
    store::Connection conn;
    ASSERT_TRUE(store::Connection::Open(server.db(), false, &conn).ok());
    store::StudyStore st(std::move(conn));
    std::optional<std::pair<std::string, int64_t>> key;
    ASSERT_TRUE(st.FindIdempotencyKey("local", "old-key", &key).ok());
    ASSERT_TRUE(key.has_value());
    EXPECT_EQ(key->first, hash);
    EXPECT_EQ(key->second, id);
  }
  // The request that created it, replayed under its key, finds it.
  const json request = {
      {"algorithms", {"SD"}},
      {"mpr", {0.5}},
      {"iterations", 3},
      {"params", {{"time.dt_s", 0.0005}, {"time.t_max_s", 1}}}};
  httplib::Headers old_key = {{"Idempotency-Key", "old-key"}};
  auto replay =
      cli->Post("/api/v1/studies", old_key, request.dump(), "application/json");
  ASSERT_EQ(replay->status, 200) << replay->body;
  EXPECT_EQ(replay->get_header_value("Idempotent-Replayed"), "true");
  EXPECT_EQ(json::parse(replay->body)["id"], id);
  // A new request with that step is refused with today's range (and so is
  // another request under the old key).
  httplib::Headers other = {{"Idempotency-Key", "other-key"}};
  auto r =
      cli->Post("/api/v1/studies", other, request.dump(), "application/json");
  std::string why;
  ASSERT_TRUE(IsProblem(r, 400, &why)) << why;
  json changed = request;
  changed["iterations"] = 4;
  EXPECT_EQ(
      cli->Post("/api/v1/studies", old_key, changed.dump(), "application/json")
          ->status,
      400);
  r = Post(*cli, {{"algorithms", {"SD"}},
                  {"mpr", {0.5}},
                  {"iterations", 3},
                  {"params", {{"time.dt_s", 0.0005}}}});
  ASSERT_TRUE(IsProblem(r, 400, &why)) << why;
  EXPECT_NE(r->body.find("params.time.dt_s"), std::string::npos) << r->body;
  EXPECT_NE(r->body.find("[0.001, 1]"), std::string::npos) << r->body;
}

}  // namespace
}  // namespace platoonlab::testing
