// The REST API against a real server process: submit -> poll -> summary equal
// to the CLI's, cancel, idempotency, pagination, CSV, trajectory, static files,
// metrics, and every answer checked against openapi.json.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

constexpr const char* kJson = "application/json";

class ApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<ServerProcess>(
        dir_.path(), std::vector<std::string>{"--max-active-studies", "50"});
    ASSERT_TRUE(server_->Start()) << server_->Log();
    cli_ = server_->Client();
    auto res = cli_->Get("/api/v1/openapi.json");
    ASSERT_TRUE(res && res->status == 200);
    openapi_ = json::parse(res->body);
  }

  int64_t Submit(const json& body, int expect = 201) {
    auto res = cli_->Post("/api/v1/studies", body.dump(), kJson);
    EXPECT_TRUE(res && res->status == expect)
        << (res ? res->body : "no answer");
    if (!res || res->status != expect) return 0;
    json study = json::parse(res->body);
    ExpectValid("Study", study);
    return study["id"];
  }

  void ExpectValid(const std::string& schema, const json& value) {
    auto errors = ValidateSchema(openapi_, SchemaRef(schema), value);
    EXPECT_TRUE(errors.empty())
        << schema << ": " << (errors.empty() ? "" : errors[0]);
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<httplib::Client> cli_;
  json openapi_;
};

TEST_F(ApiTest, SubmitPollSummaryIsByteIdenticalToTheCli) {
  const json body = {{"name", "equal to the CLI"},
                     {"algorithms", {"SD", "DB", "SMC"}},
                     {"mpr", {{"from", 0}, {"to", 1}, {"step", 0.5}}},
                     {"iterations", 200},
                     {"seed", 11},
                     {"params", {{"sd.time_headway_s", 1.2}}}};
  auto res = cli_->Post("/api/v1/studies", body.dump(), kJson);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 201) << res->body;
  json created = json::parse(res->body);
  const int64_t id = created["id"];
  EXPECT_EQ(res->get_header_value("Location"),
            "/api/v1/studies/" + std::to_string(id));
  EXPECT_EQ(created["iterations_total"], 1800);
  EXPECT_EQ(created["config"]["sd.time_headway_s"], 1.2);

  json done = WaitForStudy(*cli_, id);
  ASSERT_EQ(done["status"], "successful") << done.dump();
  EXPECT_EQ(done["progress"], 100);
  EXPECT_EQ(done["iterations_done"], 1800);
  EXPECT_TRUE(done["started"].is_string());
  EXPECT_TRUE(done["finished"].is_string());
  ExpectValid("Study", done);

  auto summary =
      cli_->Get(("/api/v1/studies/" + std::to_string(id) + "/summary").c_str());
  ASSERT_TRUE(summary && summary->status == 200);
  ExpectValid("Summary", json::parse(summary->body));

  std::string out;
  const std::string cli_json = dir_.File("cli.json");
  ASSERT_EQ(
      RunCli(
          "run --algorithms SD,DB,SMC --mpr 0:1:0.5 --iterations 200 --seed 11 "
          "--set sd.time_headway_s=1.2 --threads 2 --json " +
              cli_json,
          &out),
      0)
      << out;
  EXPECT_EQ(summary->body, ReadFile(cli_json));

  // Conditional GET: the same ETag gives 304 with no body.
  const std::string etag = summary->get_header_value("ETag");
  ASSERT_FALSE(etag.empty());
  httplib::Headers h = {{"If-None-Match", etag}};
  auto again = cli_->Get(
      ("/api/v1/studies/" + std::to_string(id) + "/summary").c_str(), h);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  EXPECT_TRUE(again->body.empty());
}

TEST_F(ApiTest, SummaryOfARunningStudyIsPartial) {
  // TKED iterations take milliseconds: this study runs for seconds.
  const int64_t id =
      Submit({{"algorithms", {"TKED"}}, {"mpr", {0.5}}, {"iterations", 2000}});
  json study;
  for (int i = 0; i < 400; ++i) {
    study = json::parse(
        cli_->Get(("/api/v1/studies/" + std::to_string(id)).c_str())->body);
    if (study["iterations_done"] > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_EQ(study["status"], "running");
  auto summary =
      cli_->Get(("/api/v1/studies/" + std::to_string(id) + "/summary").c_str());
  ASSERT_TRUE(summary && summary->status == 200);
  json doc = json::parse(summary->body);
  EXPECT_EQ(doc["partial"], true);
  ExpectValid("Summary", doc);
  ASSERT_EQ(
      cli_->Delete(("/api/v1/studies/" + std::to_string(id)).c_str())->status,
      200);
}

TEST_F(ApiTest, PartialSummariesGrowIntoTheCliDocument) {
  // Long enough for several background refreshes of the partial summary
  // (at most one a second, or five times the CPU time of the last
  // incremental one): 216,000 iterations, ~3 s on two quiet cores under the
  // batched engine.
  const int64_t id = Submit({{"algorithms", {"SMC", "SD"}},
                             {"mpr", {0, 0.5, 1}},
                             {"iterations", 36000},
                             {"seed", 99}});
  const std::string path = "/api/v1/studies/" + std::to_string(id);
  std::map<std::string, int64_t>
      seen;  // point -> iterations in the last partial summary
  int partials = 0, grew = 0;
  for (int i = 0; i < 600; ++i) {
    json study = json::parse(cli_->Get(path.c_str())->body);
    if (study["status"] != "running" && study["status"] != "accepted") break;
    auto res = cli_->Get((path + "/summary").c_str());
    ASSERT_TRUE(res && res->status == 200);
    json doc = json::parse(res->body);
    if (doc.value("partial", false)) {
      ++partials;
      bool more = false;
      for (const auto& p : doc["points"]) {
        const std::string key =
            p["algorithm"].get<std::string>() + p["mpr"].dump();
        EXPECT_GE(p["iterations"].get<int64_t>(), seen[key]) << key;
        more = more || p["iterations"].get<int64_t>() > seen[key];
        seen[key] = p["iterations"];
      }
      grew += more;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(WaitForStudy(*cli_, id)["status"], "successful");
  EXPECT_GE(partials, 3);
  EXPECT_GE(grew, 2) << "the partial summary was never refreshed";
  auto summary = cli_->Get((path + "/summary").c_str());
  std::string out;
  ASSERT_EQ(
      RunCli(
          "run --algorithms SMC,SD --mpr 0,0.5,1 --iterations 36000 --seed 99 "
          "--threads 2 --json " +
              dir_.File("cli.json"),
          &out),
      0)
      << out;
  EXPECT_EQ(summary->body, ReadFile(dir_.File("cli.json")));
}

TEST_F(ApiTest, CancelStopsWithinAChunkAndKeepsWhatWasComputed) {
  const std::string path =
      "/api/v1/studies/" + std::to_string(Submit({{"algorithms", {"TKED"}},
                                                  {"mpr", {0.3, 0.7}},
                                                  {"iterations", 2000}}));
  json study;
  for (int i = 0; i < 400; ++i) {
    study = json::parse(cli_->Get(path.c_str())->body);
    if (study["iterations_done"] >= 8) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_GE(study["iterations_done"], 8);
  auto res = cli_->Delete(path.c_str());
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  json dismissed = json::parse(res->body);
  EXPECT_EQ(dismissed["status"], "dismissed");
  ExpectValid("Study", dismissed);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  json later = json::parse(cli_->Get(path.c_str())->body);
  EXPECT_EQ(later["status"], "dismissed");
  EXPECT_EQ(later["iterations_done"], dismissed["iterations_done"])
      << "work went on";
  EXPECT_LT(later["iterations_done"], 4000);
  // The records computed before the cancel are kept: one CSV row each.
  auto csv = cli_->Get((path + "/iterations?format=csv").c_str());
  ASSERT_TRUE(csv && csv->status == 200);
  const int64_t rows = std::count(csv->body.begin(), csv->body.end(), '\n') - 1;
  EXPECT_EQ(rows, later["iterations_done"].get<int64_t>());
  // Cancelling again is harmless; purge deletes the records.
  EXPECT_EQ(cli_->Delete(path.c_str())->status, 200);
  auto purged = cli_->Delete((path + "?purge=true").c_str());
  ASSERT_EQ(purged->status, 200);
  EXPECT_EQ(json::parse(purged->body)["iterations_done"], 0);
  auto empty = cli_->Get((path + "/iterations").c_str());
  EXPECT_TRUE(json::parse(empty->body)["iterations"].empty());
}

TEST_F(ApiTest, CancelOfAFinishedStudyIsAConflict) {
  const int64_t id =
      Submit({{"algorithms", {"SD"}}, {"mpr", {0}}, {"iterations", 10}});
  ASSERT_EQ(WaitForStudy(*cli_, id)["status"], "successful");
  auto res = cli_->Delete(("/api/v1/studies/" + std::to_string(id)).c_str());
  std::string why;
  EXPECT_TRUE(IsProblem(res, 409, &why)) << why;
}

TEST_F(ApiTest, IdempotencyKeyReturnsTheSameStudy) {
  const json body = {
      {"algorithms", {"SD"}}, {"mpr", {0.5}}, {"iterations", 20}};
  httplib::Headers key = {{"Idempotency-Key", "paper-fig-3"}};
  auto first = cli_->Post("/api/v1/studies", key, body.dump(), kJson);
  auto second = cli_->Post("/api/v1/studies", key, body.dump(), kJson);
  ASSERT_TRUE(first && second);
  ASSERT_EQ(first->status, 201);
  ASSERT_EQ(second->status, 200) << second->body;
  EXPECT_EQ(second->get_header_value("Idempotent-Replayed"), "true");
  EXPECT_EQ(json::parse(first->body)["id"], json::parse(second->body)["id"]);
  EXPECT_EQ(first->get_header_value("Location"),
            second->get_header_value("Location"));
  // The same key with another request is refused.
  json other = body;
  other["iterations"] = 21;
  std::string why;
  EXPECT_TRUE(IsProblem(cli_->Post("/api/v1/studies", key, other.dump(), kJson),
                        422, &why))
      << why;
  // Without the key, the same body makes a new study.
  auto third = cli_->Post("/api/v1/studies", body.dump(), kJson);
  EXPECT_NE(json::parse(third->body)["id"], json::parse(first->body)["id"]);
  auto list = json::parse(cli_->Get("/api/v1/studies")->body);
  EXPECT_EQ(list["studies"].size(), 2u);
}

TEST_F(ApiTest, StudiesArePaginatedNewestFirst) {
  std::vector<int64_t> ids;
  for (int i = 0; i < 5; ++i) {
    std::string name = "s";
    name += std::to_string(i);
    ids.push_back(Submit({{"name", name},
                          {"algorithms", {"SD"}},
                          {"mpr", {0}},
                          {"iterations", 1}}));
  }
  for (int64_t id : ids) WaitForStudy(*cli_, id);
  std::vector<int64_t> seen;
  std::string url = "/api/v1/studies?limit=2";
  int pages = 0;
  while (!url.empty() && pages < 10) {
    auto res = cli_->Get(url.c_str());
    ASSERT_TRUE(res && res->status == 200) << url;
    json page = json::parse(res->body);
    ExpectValid("StudyList", page);
    EXPECT_LE(page["studies"].size(), 2u);
    for (const auto& s : page["studies"]) seen.push_back(s["id"]);
    url = page["next"].is_null() ? "" : page["next"].get<std::string>();
    ++pages;
  }
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(seen, std::vector<int64_t>(ids.rbegin(), ids.rend()));
  auto filtered = json::parse(
      cli_->Get("/api/v1/studies?status=successful&owner=local")->body);
  EXPECT_EQ(filtered["studies"].size(), 5u);
  auto none = json::parse(cli_->Get("/api/v1/studies?status=failed")->body);
  EXPECT_TRUE(none["studies"].empty());
  EXPECT_TRUE(none["next"].is_null());
}

TEST_F(ApiTest, IterationsAndCrashesAsJsonPagesAndCsv) {
  const int64_t id = Submit({{"algorithms", {"DB", "SD"}},
                             {"mpr", {0, 1}},
                             {"iterations", 150},
                             {"seed", 3}});
  ASSERT_EQ(WaitForStudy(*cli_, id)["status"], "successful");
  const std::string base = "/api/v1/studies/" + std::to_string(id);

  // JSON pages of 250 through every iteration, in key order, no repeats.
  std::set<std::string> keys;
  std::string url = base + "/iterations?limit=250";
  int64_t rows = 0;
  while (!url.empty()) {
    json page = json::parse(cli_->Get(url.c_str())->body);
    ExpectValid("IterationList", page);
    for (const auto& r : page["iterations"]) {
      keys.insert(r["algorithm"].get<std::string>() + "/" +
                  r["mpr_index"].dump() + "/" + r["iteration"].dump());
      ++rows;
    }
    url = page["next"].is_null() ? "" : page["next"].get<std::string>();
  }
  EXPECT_EQ(rows, 600);
  EXPECT_EQ(keys.size(), 600u);

  // One point, as CSV: a header row, then 150 rows with the point's values.
  auto csv =
      cli_->Get((base + "/iterations?algorithm=SD&mpr=1&format=csv").c_str());
  ASSERT_TRUE(csv && csv->status == 200);
  EXPECT_EQ(csv->get_header_value("Content-Type"), "text/csv; charset=utf-8");
  std::istringstream lines(csv->body);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(
      line.rfind(
          "algorithm,mpr,mpr_index,iteration,stream_seed,layout,crashes,", 0),
      0u);
  int n = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(line.rfind("SD,1,1," + std::to_string(n) + ",", 0), 0u) << line;
    ++n;
  }
  EXPECT_EQ(n, 150);

  // Crashes: as many rows as the summary counts.
  json summary = json::parse(cli_->Get((base + "/summary").c_str())->body);
  int64_t crashes = 0;
  for (const auto& p : summary["points"])
    crashes += p["crashes"].get<int64_t>();
  ASSERT_GT(crashes, 0);
  auto ccsv = cli_->Get((base + "/crashes?format=csv").c_str());
  EXPECT_EQ(std::count(ccsv->body.begin(), ccsv->body.end(), '\n') - 1,
            crashes);
  json cpage =
      json::parse(cli_->Get((base + "/crashes?limit=5").c_str())->body);
  ExpectValid("CrashList", cpage);
  EXPECT_EQ(cpage["crashes"].size(), std::min<int64_t>(5, crashes));
  if (crashes > 5) {
    json next =
        json::parse(cli_->Get(cpage["next"].get<std::string>().c_str())->body);
    EXPECT_NE(next["crashes"][0], cpage["crashes"][4]);
  }
}

TEST_F(ApiTest, TrajectoryIsTheTraceRecomputed) {
  const int64_t id = Submit({{"algorithms", {"SMC"}},
                             {"mpr", {0.5}},
                             {"iterations", 30},
                             {"seed", 5}});
  ASSERT_EQ(WaitForStudy(*cli_, id)["status"], "successful");
  auto res = cli_->Get(("/api/v1/studies/" + std::to_string(id) +
                        "/trajectory?algorithm=SMC&mpr=0.5&iteration=17")
                           .c_str());
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  json t = json::parse(res->body);
  ExpectValid("Trajectory", t);
  EXPECT_EQ(t["cars"].size(), 11u);
  EXPECT_EQ(t["cars"][0]["type"], "leader");
  EXPECT_DOUBLE_EQ(t["dt_s"].get<double>(), 0.1);

  std::string csv;
  ASSERT_EQ(
      RunCli("trace --algorithm SMC --mpr 0.5 --iteration 17 --seed 5 --csv " +
                 dir_.File("trace.csv"),
             &csv),
      0);
  std::istringstream lines(ReadFile(dir_.File("trace.csv")));
  std::string line;
  std::getline(lines, line);  // header
  size_t i = 0;
  while (std::getline(lines, line)) {
    ASSERT_LT(i, t["samples"].size());
    const json& s = t["samples"][i++];
    double ts, x, v;
    int car;
    ASSERT_EQ(
        std::sscanf(line.c_str(), "%lf,%d,%*[^,],%lf,%lf", &ts, &car, &x, &v),
        4)
        << line;
    EXPECT_EQ(s["car"], car);
    EXPECT_NEAR(s["x"].get<double>(), x, 1e-6);
    EXPECT_NEAR(s["v"].get<double>(), v, 1e-6);
    if (car == 1) {
      EXPECT_TRUE(s["gap"].is_null());
    }
  }
  EXPECT_EQ(i, t["samples"].size());

  std::string why;
  EXPECT_TRUE(
      IsProblem(cli_->Get(("/api/v1/studies/" + std::to_string(id) +
                           "/trajectory?algorithm=SMC&mpr=0.5&iteration=30")
                              .c_str()),
                400, &why))
      << why;
  EXPECT_TRUE(
      IsProblem(cli_->Get(("/api/v1/studies/" + std::to_string(id) +
                           "/trajectory?algorithm=SD&mpr=0.5&iteration=1")
                              .c_str()),
                400, &why))
      << why;
}

TEST_F(ApiTest, AlgorithmsListEveryParameter) {
  auto res = cli_->Get("/api/v1/algorithms");
  ASSERT_TRUE(res && res->status == 200);
  json doc = json::parse(res->body);
  ExpectValid("Algorithms", doc);
  // The catalogue's order: the paper's four (paper = true) first, then the
  // literature's baselines.
  std::vector<std::string> names;
  std::vector<bool> paper;
  for (const auto& a : doc["algorithms"]) {
    names.push_back(a["name"]);
    paper.push_back(a["paper"]);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"DB", "SD", "SMC", "TKED", "ACC",
                                             "CACC_PATH", "CACC_PLOEG",
                                             "MS_ACC", "MS_CACC"}));
  EXPECT_EQ(paper, (std::vector<bool>{true, true, true, true, false, false,
                                      false, false, false}));
  std::string params;
  ASSERT_EQ(RunCli("params", &params), 0);
  for (const auto& p : doc["parameters"]) {
    EXPECT_NE(params.find(p["key"].get<std::string>()), std::string::npos)
        << p["key"];
    if (p["kind"] == "choice") {
      EXPECT_FALSE(p["choices"].empty());
    }
  }
  EXPECT_GT(doc["parameters"].size(), 30u);
}

// Scenario keys (docs/model.md section 11): bad values are a 400 naming the
// field, and nothing is stored; a good profile is stored with the study.
TEST_F(ApiTest, ScenarioKeysAreValidatedAndTheProfileIsStored) {
  const json base = {{"algorithms", {"SD"}},
                     {"mpr", json::array({0.2})},
                     {"iterations", 8},
                     {"seed", 5}};
  auto refused = [&](json body, const std::string& field,
                     const std::string& words) {
    auto res = cli_->Post("/api/v1/studies", body.dump(), kJson);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400) << res->body;
    EXPECT_NE(res->body.find("\"" + field + "\""), std::string::npos)
        << field << ": " << res->body;
    EXPECT_NE(res->body.find(words), std::string::npos) << res->body;
  };
  json b = base;
  b["params"] = {{"icv.placement", "explicit"}, {"icv.positions", "2,5,12"}};
  refused(b, "params.icv.positions", "car 12 is outside the platoon");
  b["params"] = {{"icv.placement", "explicit"}, {"icv.positions", {2, 40}}};
  refused(b, "params.icv.positions", "car 40 is outside the platoon");
  b = base;
  b["mpr"] = json::array({0.5});
  b["params"] = {{"icv.placement", "explicit"}, {"icv.positions", "2,3"}};
  refused(b, "params.icv.positions", "lists 2");
  b = base;
  b["params"] = {{"lead.manoeuvre", "profile"}};
  refused(b, "lead_profile", "is required");
  b["lead_profile"] = "0,-3";
  refused(b, "lead_profile", "is not {");
  b["lead_profile"] = {{"t_s", {0, 1}}, {"a_mps2", {-3, "x"}}};
  refused(b, "lead_profile.a_mps2", "is not a number");
  b["lead_profile"] = {{"t_s", {0, 1}}, {"a_mps2", {-3}}};
  refused(b, "lead_profile", "2 times but 1 accelerations");
  json big_t = json::array(), big_a = json::array();
  for (int i = 0; i <= 10000; ++i) {
    big_t.push_back(i);
    big_a.push_back(-1);
  }
  b["lead_profile"] = {{"t_s", big_t}, {"a_mps2", big_a}};
  refused(b, "lead_profile.t_s", "at most 10000");
  b["params"] = {{"v2v.loss", "gilbert_elliott"}, {"v2v.ge.p_bad_good", 0}};
  b.erase("lead_profile");
  refused(b, "params.v2v.ge.p_bad_good", "outside the valid range");
  auto list = cli_->Get("/api/v1/studies");
  ASSERT_TRUE(list && list->status == 200);
  EXPECT_TRUE(json::parse(list->body)["studies"].empty()) << list->body;

  b = base;
  b["params"] = {{"lead.manoeuvre", "profile"}, {"icv.placement", "explicit"},
                 {"icv.positions", {9, 3}},     {"fleet.truck_share", 0.2},
                 {"v2v.loss", "bernoulli"},     {"v2v.loss_p", 0.1}};
  b["lead_profile"] = {{"t_s", {0, 2}}, {"a_mps2", {-4, -4}}};
  const int64_t id = Submit(b);
  ASSERT_GT(id, 0);
  json done = WaitForStudy(*cli_, id);
  ASSERT_EQ(done["status"], "successful") << done.dump();
  EXPECT_EQ(done["config"]["icv.positions"], "9,3");
  EXPECT_EQ(done["config"]["lead_profile"], b["lead_profile"]);
  ExpectValid("Study", done);
}

TEST_F(ApiTest, HealthMetricsAndOpenApi) {
  auto health = cli_->Get("/healthz");
  ASSERT_TRUE(health && health->status == 200);
  ExpectValid("Health", json::parse(health->body));
  EXPECT_EQ(openapi_["openapi"], "3.1.0");
  for (const char* p :
       {"/api/v1/studies", "/api/v1/studies/{id}",
        "/api/v1/studies/{id}/summary", "/api/v1/studies/{id}/iterations",
        "/api/v1/studies/{id}/crashes", "/api/v1/studies/{id}/trajectory",
        "/api/v1/algorithms", "/healthz", "/metrics"}) {
    EXPECT_TRUE(openapi_["paths"].contains(p)) << p;
  }
  const int64_t id =
      Submit({{"algorithms", {"SD"}}, {"mpr", {0}}, {"iterations", 64}});
  WaitForStudy(*cli_, id);
  auto metrics = cli_->Get("/metrics");
  ASSERT_TRUE(metrics && metrics->status == 200);
  const std::string& m = metrics->body;
  EXPECT_EQ(metrics->get_header_value("Content-Type"),
            "text/plain; version=0.0.4");
  for (const char* want : {"platoonlab_queue_depth ",
                           "platoonlab_studies{status=\"successful\"} 1",
                           "platoonlab_iterations_per_second ",
                           "platoonlab_iterations_committed_total 64",
                           "platoonlab_http_requests_total{route=\"/api/v1/"
                           "studies\",method=\"POST\",status=\"201\"} 1",
                           "platoonlab_http_request_duration_seconds_bucket{"
                           "route=\"/healthz\",le=\"+Inf\"} 1"}) {
    EXPECT_NE(m.find(want), std::string::npos) << want << "\n" << m;
  }
}

TEST_F(ApiTest, DashboardFilesWithTypesAndNoEscape) {
  auto index = cli_->Get("/");
  ASSERT_TRUE(index && index->status == 200);
  EXPECT_EQ(index->get_header_value("Content-Type"),
            "text/html; charset=utf-8");
  EXPECT_EQ(index->body, ReadFile(WebDir() + "/index.html"));
  auto js = cli_->Get("/js/api.js");
  ASSERT_TRUE(js && js->status == 200);
  EXPECT_EQ(js->get_header_value("Content-Type"),
            "text/javascript; charset=utf-8");
  auto css = cli_->Get("/css/app.css");
  EXPECT_EQ(css->get_header_value("Content-Type"), "text/css; charset=utf-8");
  // The npm-installed libraries, as index.html loads them (present after npm
  // ci).
  const std::string lib = "/node_modules/vega/build/vega.min.js";
  if (!ReadFile(WebDir() + lib).empty()) {
    auto vega = cli_->Get(lib.c_str());
    ASSERT_TRUE(vega && vega->status == 200);
    EXPECT_EQ(vega->get_header_value("Content-Type"),
              "text/javascript; charset=utf-8");
    EXPECT_EQ(vega->body, ReadFile(WebDir() + lib));
    auto map = cli_->Get("/node_modules/vega/build/vega.module.js.map");
    EXPECT_EQ(map->get_header_value("Content-Type"), "application/json");
    auto schema = cli_->Get("/node_modules/vega/build/vega-schema.json");
    EXPECT_EQ(schema->get_header_value("Content-Type"), "application/json");
  }
  std::string why;
  for (const char* bad :
       {"/js/", "/js", "/nope.js", "/../CMakeLists.txt", "/js/../../README.md",
        "/%2e%2e/CMakeLists.txt", "/js/..%2f..%2fCMakeLists.txt"}) {
    EXPECT_TRUE(IsProblem(cli_->Get(bad), 404, &why)) << bad << ": " << why;
  }
  // The raw form of ".." (clients normalise it away).
  std::string raw = RawExchange(
      server_->port(),
      "GET /../../etc/passwd HTTP/1.1\r\nHost: localhost\r\nConnection: "
      "close\r\n\r\n");
  EXPECT_EQ(RawStatus(raw), 404) << raw.substr(0, 200);
  EXPECT_EQ(raw.find("root:"), std::string::npos);
}

}  // namespace
}  // namespace platoonlab::testing
