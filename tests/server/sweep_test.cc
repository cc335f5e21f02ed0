// Sweep studies against a real server (docs/model.md "Sweeps", docs/api.md):
// the study request's sweep, the summary equal to the CLI's, the sweep values
// in records and CSV, ?sweep.<key>= filters, /trajectory at a sweep point,
// /compare paired by iteration, claims not_covered, and bad sweeps refused
// with nothing stored.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

constexpr const char* kKey = "hv.reaction_time_s.mean";

httplib::Result Post(httplib::Client& cli, const json& body) {
  return cli.Post("/api/v1/studies", body.dump(), "application/json");
}

std::string StudyPath(int64_t id, const std::string& rest) {
  return "/api/v1/studies/" + std::to_string(id) + rest;
}

// crashes per iteration of the /iterations rows of one point, by iteration.
std::map<int64_t, double> Crashes(httplib::Client& cli, int64_t id,
                                  const std::string& query) {
  std::map<int64_t, double> out;
  auto r = cli.Get(StudyPath(id, "/iterations?limit=1000&" + query).c_str());
  EXPECT_TRUE(r && r->status == 200) << (r ? r->body : "no answer");
  if (!r || r->status != 200) return out;
  const json doc = json::parse(r->body);
  for (const json& row : doc["iterations"])
    out[row["iteration"].get<int64_t>()] = row["crashes"].get<double>();
  return out;
}

TEST(SweepTest, ASweepStudyRunsFiltersAndCompares) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const json body = {
      {"algorithms", {"SD", "DB"}},
      {"mpr", {0, 0.5}},
      {"iterations", 40},
      {"seed", 3},
      {"sweep", {{{"key", kKey}, {"from", 0.8}, {"to", 1.4}, {"step", 0.6}}}}};
  auto r = Post(*cli, body);
  ASSERT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
  const int64_t id = json::parse(r->body)["id"];
  const json done = WaitForStudy(*cli, id);
  ASSERT_EQ(done["status"], "successful") << done.dump();
  EXPECT_EQ(done["iterations_total"], 2 * 2 * 2 * 40);
  EXPECT_EQ(done["sweep"], json::parse(R"([{"key": "hv.reaction_time_s.mean",
                             "values": [0.8, 1.4]}])"));

  // The summary is the CLI's, byte for byte.
  auto summary = cli->Get(StudyPath(id, "/summary").c_str());
  ASSERT_EQ(summary->status, 200);
  std::string cli_summary;
  ASSERT_EQ(
      RunCli("run --algorithms SD,DB --mpr 0,0.5 --iterations 40 "
             "--seed 3 --sweep " +
                 std::string(kKey) + "=0.8,1.4 --json " + dir.File("cli.json"),
             &cli_summary),
      0)
      << cli_summary;
  EXPECT_EQ(summary->body, ReadFile(dir.File("cli.json")));
  const json s = json::parse(summary->body);
  ASSERT_EQ(s["points"].size(), 8u);
  EXPECT_EQ(s["points"][2]["sweep"][kKey], 1.4);
  EXPECT_EQ(s["points"][2]["mpr"], 0);

  // Records carry the sweep value; the filter names one point.
  const std::string q14 =
      std::string("algorithm=SD&mpr=0.5&sweep.") + kKey + "=1.4";
  auto it = cli->Get(StudyPath(id, "/iterations?" + q14).c_str());
  ASSERT_EQ(it->status, 200) << it->body;
  const json rows = json::parse(it->body)["iterations"];
  ASSERT_EQ(rows.size(), 40u);
  for (const json& row : rows) {
    EXPECT_EQ(row["sweep." + std::string(kKey)], 1.4);
    EXPECT_EQ(row["mpr"], 0.5);
    EXPECT_EQ(row["mpr_index"], 3);  // sweep point 1 x 2 MPRs + MPR index 1
  }
  // Only the sweep: both MPRs of SD at 0.8.
  auto both = cli->Get(
      StudyPath(id, std::string("/iterations?algorithm=SD&limit=1000&sweep.") +
                        kKey + "=0.8")
          .c_str());
  ASSERT_EQ(both->status, 200);
  EXPECT_EQ(json::parse(both->body)["iterations"].size(), 80u);
  auto csv = cli->Get(StudyPath(id, "/crashes?format=csv").c_str());
  ASSERT_EQ(csv->status, 200);
  EXPECT_EQ(csv->body.rfind(
                "algorithm,mpr,sweep." + std::string(kKey) + ",mpr_index,", 0),
            0u)
      << csv->body.substr(0, 120);
  for (const std::string& bad :
       {std::string("sweep.hv.nope=1"), "sweep." + std::string(kKey) + "=1.1",
        "sweep." + std::string(kKey) + "=x"}) {
    auto b = cli->Get(StudyPath(id, "/iterations?" + bad).c_str());
    std::string why;
    EXPECT_TRUE(IsProblem(b, 400, &why)) << bad << ": " << why;
  }

  // /trajectory at a sweep point; without the swept key it is refused.
  auto t = cli->Get(StudyPath(id, "/trajectory?iteration=4&" + q14).c_str());
  ASSERT_EQ(t->status, 200) << t->body;
  EXPECT_EQ(json::parse(t->body)["sweep"][kKey], 1.4);
  auto t2 = cli->Get(
      StudyPath(id, "/trajectory?algorithm=SD&mpr=0.5&iteration=4").c_str());
  std::string why;
  EXPECT_TRUE(IsProblem(t2, 400, &why)) << why;
  EXPECT_NE(t2->body.find("sweep." + std::string(kKey)), std::string::npos);

  // /compare: the paired difference of two sweep points, from the records.
  const std::map<int64_t, double> hi = Crashes(*cli, id, q14);
  const std::map<int64_t, double> lo = Crashes(
      *cli, id, std::string("algorithm=SD&mpr=0.5&sweep.") + kKey + "=0.8");
  ASSERT_EQ(hi.size(), 40u);
  ASSERT_EQ(lo.size(), 40u);
  double mean = 0;
  for (const auto& [j, c] : hi) mean += (c - lo.at(j)) / 10.0;  // 10 followers
  mean /= 40;
  auto c = cli->Get(StudyPath(id, std::string("/compare?a=SD@0.5@") + kKey +
                                      "=1.4&b=SD@0.5@" + kKey +
                                      "=0.8&metric=crash_rate")
                        .c_str());
  ASSERT_EQ(c->status, 200) << c->body;
  const json cmp = json::parse(c->body);
  EXPECT_EQ(cmp["n"], 40);
  EXPECT_NEAR(cmp["difference"].get<double>(), mean, 1e-12);
  EXPECT_LE(cmp["ci95"][0].get<double>(), mean);
  EXPECT_GE(cmp["ci95"][1].get<double>(), mean);
  EXPECT_GE(cmp["p"].get<double>(), 0.0);
  EXPECT_LE(cmp["p"].get<double>(), 1.0);
  auto c2 = cli->Get(StudyPath(id, "/compare?a=SD@0.5&b=DB@0.5").c_str());
  EXPECT_TRUE(IsProblem(c2, 400, &why)) << why;

  // Not the paper's design: every claim not_covered.
  for (int i = 0; i < 100; ++i) {
    auto cl = cli->Get(StudyPath(id, "/claims").c_str());
    if (cl->status == 503) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    ASSERT_EQ(cl->status, 200) << cl->body;
    const json doc = json::parse(cl->body);
    for (const json& claim : doc["claims"])
      EXPECT_EQ(claim["verdict"], "not_covered") << claim["id"];
    break;
  }
}

TEST(SweepTest, CompareOfAStudyWithoutASweepIsPairedByIteration) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  auto r = Post(*cli, {{"algorithms", {"SD", "DB"}},
                       {"mpr", {0.5}},
                       {"iterations", 60},
                       {"seed", 11}});
  ASSERT_TRUE(r && r->status == 201);
  const int64_t id = json::parse(r->body)["id"];
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
  const auto sd = Crashes(*cli, id, "algorithm=SD"),
             db = Crashes(*cli, id, "algorithm=DB");
  ASSERT_EQ(sd.size(), 60u);
  std::vector<double> d;
  for (const auto& [j, c] : db) d.push_back(c - sd.at(j));
  double m = 0, ss = 0;
  for (double v : d) m += v / d.size();
  for (double v : d) ss += (v - m) * (v - m);
  const double se = std::sqrt(ss / (d.size() - 1) / d.size());
  auto c =
      cli->Get(StudyPath(id,
                         "/compare?a=DB@0.5&b=SD@0.5&metric=mean_crashes_per_"
                         "iteration")
                   .c_str());
  ASSERT_EQ(c->status, 200) << c->body;
  const json cmp = json::parse(c->body);
  EXPECT_EQ(cmp["n"], 60);
  EXPECT_NEAR(cmp["difference"].get<double>(), m, 1e-12);
  EXPECT_NEAR(cmp["ci95"][1].get<double>() - cmp["ci95"][0].get<double>(),
              2 * 1.959963984540054 * se, 1e-9);
  std::string why;
  EXPECT_TRUE(IsProblem(
      cli->Get(StudyPath(id, "/compare?a=DB@0.5&b=SD@0.5&metric=x").c_str()),
      400, &why));
  EXPECT_TRUE(
      IsProblem(cli->Get(StudyPath(id, "/compare?a=DB@0.7&b=SD@0.5").c_str()),
                400, &why));
}

TEST(SweepTest, BadSweepsAreRefusedAndNothingIsStored) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--max-study-cost", "5e8"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  auto with_sweep = [](const json& sweep) {
    return json{{"algorithms", {"SD"}},
                {"mpr", {0.5}},
                {"iterations", 10},
                {"sweep", sweep}};
  };
  const std::pair<json, std::string> cases[] = {
      {json::array({{{"key", "hv.nope"}, {"values", {1, 2}}}}), "sweep[0].key"},
      {json::array({{{"key", kKey}, {"from", 1}, {"to", 2}, {"step", 0}}}),
       "sweep[0].step"},
      {json::array({{{"key", kKey}, {"from", 0}, {"to", 10}, {"step", 1e-5}}}),
       "sweep[0].step"},
      {json::array({{{"key", kKey}, {"values", {1}}},
                    {{"key", kKey}, {"values", {2}}}}),
       "sweep[1].key"},
      {json::array({{{"key", "hv.reaction"}, {"values", {0, 1}}}}),
       "sweep[0].key"},
      {json::array({{{"key", kKey}, {"values", {1, 20}}}}), "sweep[0]"},
      {json{{"key", kKey}}, "sweep"},
  };
  for (const auto& [sweep, field] : cases) {
    auto r = Post(*cli, with_sweep(sweep));
    std::string why;
    ASSERT_TRUE(IsProblem(r, 400, &why)) << sweep.dump() << ": " << why;
    EXPECT_EQ(json::parse(r->body)["errors"][0]["field"], field)
        << sweep.dump() << " " << r->body;
  }
  // 20 x 20 sweep points of 1000 iterations: 400x a point, over the limit.
  auto big =
      Post(*cli, {{"algorithms", {"SD"}},
                  {"mpr", {0.5}},
                  {"iterations", 1000},
                  {"sweep",
                   {{{"key", kKey}, {"from", 0.5}, {"to", 2.4}, {"step", 0.1}},
                    {{"key", "sd.time_headway_s"},
                     {"from", 0.5},
                     {"to", 2.4},
                     {"step", 0.1}}}}});
  std::string why;
  ASSERT_TRUE(IsProblem(big, 422, &why)) << why;
  const json p = json::parse(big->body);
  EXPECT_EQ(p["errors"][0]["field"].get<std::string>().rfind("sweep", 0), 0u)
      << big->body;
  EXPECT_NE(p["detail"].get<std::string>().find("400 sweep points"),
            std::string::npos)
      << big->body;
  EXPECT_EQ(QueryInt(server.db(), "SELECT COUNT(*) FROM studies"), 0);
}

}  // namespace
}  // namespace platoonlab::testing
