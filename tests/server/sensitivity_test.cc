// Sensitivity studies against a real server (docs/api.md, "Sensitivity
// studies"): POST /api/v1/studies with "kind": "sensitivity" runs the keys'
// steps as the study's points, GET /studies/{id}/sensitivity answers the
// document `platoonlab sensitivity` writes (platoonlab.sensitivity/1), bad
// requests are refused naming the field with nothing stored, a grid study has
// no sensitivity (404), and the cost model admits the study by its total.
#include <gtest/gtest.h>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

httplib::Result Post(httplib::Client& cli, const json& body) {
  return cli.Post("/api/v1/studies", body.dump(), "application/json");
}

std::string StudyPath(int64_t id, const std::string& rest) {
  return "/api/v1/studies/" + std::to_string(id) + rest;
}

const json kRequest = {
    {"kind", "sensitivity"},
    {"algorithm", "SD"},
    {"mpr", 0.5},
    {"iterations", 60},
    {"seed", 4},
    {"keys", {"hv.reaction_time_s.mean", "icv.comm_delay_steps"}},
    {"params", {{"icv.comm_delay_steps", 0}}}};

// The document without what only the server's has (or what differs by
// build): provenance, partial, progress, study.
json Comparable(json doc) {
  for (const char* k : {"provenance", "partial", "progress", "study"})
    doc.erase(k);
  return doc;
}

TEST(SensitivityStudyTest, AStudyAnswersTheDocumentTheCliWrites) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  auto r = Post(*cli, kRequest);
  ASSERT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
  const json created = json::parse(r->body);
  EXPECT_EQ(created["kind"], "sensitivity");
  EXPECT_EQ(created["algorithms"], json({"SD"}));
  const int64_t id = created["id"];
  EXPECT_EQ(created["links"]["sensitivity"], StudyPath(id, "/sensitivity"));
  const json done = WaitForStudy(*cli, id);
  ASSERT_EQ(done["status"], "successful") << done.dump();
  // The base, the reaction time down and up, the delay up (one-sided).
  EXPECT_EQ(done["iterations_total"], 4 * 60);

  auto s = cli->Get(StudyPath(id, "/sensitivity").c_str());
  ASSERT_TRUE(s && s->status == 200) << (s ? s->body : "no answer");
  const json doc = json::parse(s->body);
  EXPECT_EQ(doc["schema"], "platoonlab.sensitivity/1");
  EXPECT_EQ(doc["partial"], false);
  EXPECT_EQ(doc["progress"]["iterations_done"], 240);
  EXPECT_TRUE(doc["provenance"]["config"].is_object());
  // The resource and the document as the OpenAPI document describes them.
  auto api = cli->Get("/api/v1/openapi.json");
  ASSERT_EQ(api->status, 200);
  const json openapi = json::parse(api->body);
  EXPECT_EQ(ValidateSchema(openapi, SchemaRef("Study"), done),
            std::vector<std::string>{});
  EXPECT_EQ(ValidateSchema(openapi, SchemaRef("Sensitivity"), doc),
            std::vector<std::string>{});
  EXPECT_EQ(ValidateSchema(openapi, SchemaRef("SensitivityRequest"), kRequest),
            std::vector<std::string>{});

  std::string out;
  ASSERT_EQ(RunCli("sensitivity --algorithm SD --mpr 0.5 --iterations 60 "
                   "--seed 4 --threads 2 --keys "
                   "hv.reaction_time_s.mean,icv.comm_delay_steps --set "
                   "icv.comm_delay_steps=0 --out " +
                       dir.path(),
                   &out),
            0)
      << out;
  const json cli_doc = json::parse(ReadFile(dir.File("sensitivity.json")));
  EXPECT_EQ(Comparable(doc), Comparable(cli_doc));
  EXPECT_EQ(doc["provenance"]["config"], cli_doc["provenance"]["config"]);
  // The one-sided key says so, as the CLI does.
  EXPECT_TRUE(doc["parameters"][1]["down"].is_null());
  EXPECT_EQ(doc["parameters"][1]["one_sided"], true);

  // The records carry each point's values; an integer key's as integers.
  auto it = cli->Get(
      StudyPath(id, "/iterations?limit=1000&sweep.icv.comm_delay_steps=1")
          .c_str());
  ASSERT_EQ(it->status, 200) << it->body;
  const json rows = json::parse(it->body)["iterations"];
  ASSERT_EQ(rows.size(), 60u);
  EXPECT_EQ(rows[0]["sweep.icv.comm_delay_steps"].dump(), "1");
  EXPECT_EQ(rows[0]["mpr_index"], 3);
  // Claims: not the paper's design.
  auto summary = cli->Get(StudyPath(id, "/summary").c_str());
  ASSERT_EQ(summary->status, 200);
  EXPECT_EQ(json::parse(summary->body)["points"].size(), 4u);
}

TEST(SensitivityStudyTest, ItIsPartialWhileRunning) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  json body = kRequest;
  body["iterations"] = 3000;
  auto r = Post(*cli, body);
  ASSERT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
  const int64_t id = json::parse(r->body)["id"];
  auto s = cli->Get(StudyPath(id, "/sensitivity").c_str());
  ASSERT_TRUE(s && s->status == 200) << (s ? s->body : "no answer");
  const json doc = json::parse(s->body);
  EXPECT_EQ(doc["partial"], true);
  EXPECT_LT(doc["progress"]["iterations_done"].get<int64_t>(), 4 * 3000);
  EXPECT_EQ(doc["progress"]["iterations_total"], 4 * 3000);
  ASSERT_EQ(doc["parameters"].size(), 2u);
  for (const json& p : doc["parameters"]) {
    if (!p["up"].is_object()) continue;
    EXPECT_LE(p["up"]["crash_rate"]["n"].get<int64_t>(), 3000);
  }
  cli->Delete(StudyPath(id, "").c_str());
}

TEST(SensitivityStudyTest, BadRequestsNameTheFieldAndStoreNothing) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--max-study-cost", "1e9"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  struct Case {
    const char* field;
    json patch;
  };
  const Case cases[] = {
      {"keys[1]", {{"keys", {"hv.reaction_time_s.mean", "hv.nope"}}}},
      {"keys[0]", {{"keys", {"hv.reaction"}}}},
      {"keys[0]", {{"keys", {3}}}},
      {"keys", {{"keys", "some"}}},
      {"mpr", {{"mpr", 1.5}}},
      {"mpr", {{"mpr", {0, 0.5}}}},
      {"algorithm", {{"algorithm", "XX"}}},
      {"iterations", {{"iterations", 1}}},
      {"kind", {{"kind", "tornado"}}},
      {"algorithms", {{"algorithms", {"SD"}}}},
  };
  for (const Case& c : cases) {
    json body = kRequest;
    body.merge_patch(c.patch);
    auto r = Post(*cli, body);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->status == 400 || r->status == 422) << c.field << r->body;
    const json p = json::parse(r->body);
    bool named = false;
    for (const json& e : p["errors"]) named = named || e["field"] == c.field;
    EXPECT_TRUE(named) << c.field << ": " << r->body;
  }
  // Over the server's cost limit: 422 naming the keys and the steps.
  json big = kRequest;
  big["iterations"] = 100000;
  auto r = Post(*cli, big);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422) << r->body;
  const json p = json::parse(r->body);
  ASSERT_FALSE(p["errors"].empty()) << r->body;
  EXPECT_EQ(p["errors"][0]["field"].get<std::string>().rfind("keys, ", 0), 0u)
      << r->body;
  EXPECT_NE(p["detail"].get<std::string>().find("sensitivity steps"),
            std::string::npos)
      << r->body;
  server.Stop();
  EXPECT_EQ(QueryInt(server.db(), "SELECT COUNT(*) FROM studies"), 0);
}

TEST(SensitivityStudyTest, AGridStudyHasNoSensitivity) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  auto r = Post(*cli, {{"algorithms", {"SD"}},
                       {"mpr", {0.5}},
                       {"iterations", 5},
                       {"kind", "grid"}});
  ASSERT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
  const json created = json::parse(r->body);
  EXPECT_FALSE(created.contains("kind"));
  EXPECT_FALSE(created["links"].contains("sensitivity"));
  auto s =
      cli->Get(StudyPath(created["id"].get<int64_t>(), "/sensitivity").c_str());
  std::string why;
  EXPECT_TRUE(IsProblem(s, 404, &why)) << why;
  EXPECT_NE(s->body.find("not a sensitivity study"), std::string::npos);
  auto missing = cli->Get(StudyPath(999, "/sensitivity").c_str());
  EXPECT_TRUE(IsProblem(missing, 404, &why)) << why;
}

}  // namespace
}  // namespace platoonlab::testing
