// GET /api/v1/studies/{id}/differences against a real server (docs/api.md,
// "Sweeps and comparisons"): every point of a 2-D sweep study against one
// baseline point in one request, each entry what /compare?a=POINT&b=BASELINE
// answers for it (the same numbers), the filters, the answer's schema in
// openapi.json, and bad requests refused naming the parameter.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

constexpr const char* kRt = "hv.reaction_time_s.mean";
constexpr const char* kDelay = "icv.comm_delay_steps";

std::string StudyPath(int64_t id, const std::string& rest) {
  return "/api/v1/studies/" + std::to_string(id) + rest;
}

std::string Encode(const std::string& s) {
  return httplib::detail::encode_query_param(s);
}

TEST(DifferencesTest, EveryPointAgainstTheBaselineIsWhatCompareAnswers) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const json body = {{"algorithms", {"SD", "DB"}},
                     {"mpr", {0, 0.5}},
                     {"iterations", 30},
                     {"seed", 5},
                     {"sweep",
                      {{{"key", kRt}, {"values", {0.8, 1.6}}},
                       {{"key", kDelay}, {"values", {0, 3}}}}}};
  auto r = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
  const int64_t id = json::parse(r->body)["id"];
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");

  const std::string baseline =
      "SD@0.5@" + std::string(kRt) + "=0.8@" + kDelay + "=0";
  auto oa = cli->Get("/api/v1/openapi.json");
  ASSERT_EQ(oa->status, 200);
  const json openapi = json::parse(oa->body);
  const json schema =
      openapi["paths"]["/api/v1/studies/{id}/differences"]["get"]["responses"]
             ["200"]["content"]["application/json"]["schema"];
  ASSERT_TRUE(schema.is_object());

  for (const std::string metric :
       {"crash_rate", "mean_energy_loss_per_iteration_kj",
        "energy_loss_per_crash_kj"}) {
    auto d =
        cli->Get(StudyPath(id, "/differences?baseline=" + Encode(baseline) +
                                   "&metric=" + metric)
                     .c_str());
    ASSERT_EQ(d->status, 200) << d->body;
    const json doc = json::parse(d->body);
    EXPECT_TRUE(ValidateSchema(openapi, schema, doc).empty()) << d->body;
    EXPECT_EQ(doc["baseline"], baseline);
    EXPECT_EQ(doc["metric"], metric);
    // 2 algorithms x 4 sweep points x 2 MPRs, each once.
    ASSERT_EQ(doc["points"].size(), 16u);
    std::set<std::string> names;
    int nonzero = 0;
    for (const json& p : doc["points"]) {
      const std::string name = p["point"];
      names.insert(name);
      ASSERT_TRUE(p["sweep"].contains(kRt) && p["sweep"].contains(kDelay));
      auto c = cli->Get(StudyPath(id, "/compare?a=" + Encode(name) +
                                          "&b=" + Encode(baseline) +
                                          "&metric=" + metric)
                            .c_str());
      ASSERT_EQ(c->status, 200) << name << ": " << c->body;
      const json cmp = json::parse(c->body);
      EXPECT_EQ(p["n"], cmp["n"]) << name;
      EXPECT_EQ(p["difference"], cmp["difference"]) << name;
      EXPECT_EQ(p["ci95"], cmp["ci95"]) << name;
      EXPECT_EQ(p["p"], cmp["p"]) << name;
      if (name == baseline) {
        EXPECT_EQ(p["difference"], 0.0);
      } else if (p["difference"].is_number() &&
                 p["difference"].get<double>() != 0) {
        ++nonzero;
      }
    }
    EXPECT_EQ(names.size(), 16u);
    EXPECT_TRUE(names.count(baseline));
    EXPECT_GT(nonzero, 0) << metric;  // the sweep changes the platoons' fate
  }

  // The filters bound the points answered (the heatmap's slice).
  auto f = cli->Get(StudyPath(id, "/differences?baseline=" + Encode(baseline) +
                                      "&algorithm=DB&mpr=0.5")
                        .c_str());
  ASSERT_EQ(f->status, 200) << f->body;
  const json fd = json::parse(f->body);
  ASSERT_EQ(fd["points"].size(), 4u);
  for (const json& p : fd["points"]) {
    EXPECT_EQ(p["algorithm"], "DB");
    EXPECT_EQ(p["mpr"], 0.5);
  }
  auto g = cli->Get(StudyPath(id, "/differences?baseline=" + Encode(baseline) +
                                      "&sweep." + kDelay + "=3")
                        .c_str());
  ASSERT_EQ(g->status, 200) << g->body;
  EXPECT_EQ(json::parse(g->body)["points"].size(), 8u);

  // Bad requests: 400 naming the parameter, nothing answered.
  const std::pair<std::string, std::string> bad[] = {
      {"/differences", "baseline"},
      {"/differences?baseline=SD@0.5", "baseline"},
      {"/differences?baseline=" +
           Encode("SD@0.5@" + std::string(kRt) + "=0.9@" + kDelay + "=0"),
       "baseline"},
      {"/differences?baseline=" + Encode(baseline) + "&metric=nope", "metric"},
      {"/differences?baseline=" + Encode(baseline) + "&algorithm=TKED",
       "algorithm"},
      {"/differences?baseline=" + Encode(baseline) + "&mpr=0.7", "mpr"},
      {"/differences?baseline=" + Encode(baseline) + "&colour=red", "colour"},
  };
  for (const auto& [query, field] : bad) {
    auto b = cli->Get(StudyPath(id, query).c_str());
    std::string why;
    EXPECT_TRUE(IsProblem(b, 400, &why)) << query << ": " << why;
    EXPECT_NE(b->body.find(field), std::string::npos) << query << b->body;
  }
  std::string why;
  EXPECT_TRUE(IsProblem(
      cli->Get(
          ("/api/v1/studies/999999/differences?baseline=" + Encode(baseline))
              .c_str()),
      404, &why))
      << why;
}

TEST(DifferencesTest, AStudyWithoutASweepHasNoSweepMember) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const json body = {{"algorithms", {"SD", "DB"}},
                     {"mpr", {0, 1}},
                     {"iterations", 25},
                     {"seed", 9}};
  auto r = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
  const int64_t id = json::parse(r->body)["id"];
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
  auto d = cli->Get(
      StudyPath(id, "/differences?baseline=SD@0&metric=any_crash_probability")
          .c_str());
  ASSERT_EQ(d->status, 200) << d->body;
  const json doc = json::parse(d->body);
  ASSERT_EQ(doc["points"].size(), 4u);
  std::map<std::string, json> by;
  for (const json& p : doc["points"]) {
    EXPECT_FALSE(p.contains("sweep"));
    by[p["point"]] = p;
  }
  ASSERT_TRUE(by.count("DB@1")) << d->body;
  auto c = cli->Get(
      StudyPath(id, "/compare?a=DB@1&b=SD@0&metric=any_crash_probability")
          .c_str());
  ASSERT_EQ(c->status, 200);
  EXPECT_EQ(by["DB@1"]["difference"], json::parse(c->body)["difference"]);
  EXPECT_EQ(by["DB@1"]["n"], 25);
}

TEST(DifferencesTest, AnAnswerHoldsAtMostTenThousandPoints) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  // 2 algorithms x 11 MPRs x 501 sweep values = 11,022 points.
  const json body = {
      {"algorithms", {"SD", "DB"}},
      {"mpr", {0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1}},
      {"iterations", 1},
      {"seed", 1},
      // a small summary per point, within the summary bound
      {"params", {{"platoon.n_vehicles", 3}, {"stats.energy_bin_kj", 300}}},
      {"sweep", {{{"key", kRt}, {"from", 0.5}, {"to", 1.5}, {"step", 0.002}}}}};
  auto r = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
  const int64_t id = json::parse(r->body)["id"];
  const std::string baseline = "SD@0.5@" + std::string(kRt) + "=0.5";
  auto all = cli->Get(
      StudyPath(id, "/differences?baseline=" + Encode(baseline)).c_str());
  std::string why;
  EXPECT_TRUE(IsProblem(all, 400, &why)) << why;
  EXPECT_NE(all->body.find("11022 points"), std::string::npos) << all->body;
  EXPECT_NE(all->body.find("algorithm"), std::string::npos) << all->body;
  // One algorithm at one MPR fits, whatever the study has recorded yet.
  auto one =
      cli->Get(StudyPath(id, "/differences?baseline=" + Encode(baseline) +
                                 "&algorithm=SD&mpr=1")
                   .c_str());
  ASSERT_EQ(one->status, 200) << one->body;
  EXPECT_EQ(json::parse(one->body)["points"].size(), 501u);
  cli->Delete(StudyPath(id, "").c_str());
}

}  // namespace
}  // namespace platoonlab::testing
