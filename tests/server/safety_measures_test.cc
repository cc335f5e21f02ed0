// The surrogate safety measures over HTTP (docs/summary.md, summary/2): a
// database written before migration 0007 (tests/testdata/records_v5.sql, as
// platoonlab wrote it then) migrates, serves its summary/1 byte for byte as it
// was written then, and reads back with the new columns null, which summary/2
// says; a new study's summary/2 has every measure and matches OpenAPI.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

const char* const kIterationMeasures[] = {"tet_s", "tit_s2", "drac_max_mps2",
                                          "mttc_min_s"};
const char* const kCrashMeasures[] = {"delta_v_front_mps", "delta_v_rear_mps",
                                      "injury_risk"};

// The old database file, built from its dump.
void WriteOldDatabase(const std::string& path) {
  const std::string sql = ReadFile(std::string(PLATOONLAB_SOURCE_DIR) +
                                   "/tests/testdata/records_v5.sql");
  ASSERT_FALSE(sql.empty());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  const std::string message = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message;
  ASSERT_EQ(QueryInt(path, "PRAGMA user_version"), 5);
}

json GetJson(httplib::Client& cli, const std::string& path) {
  auto r = cli.Get(path.c_str());
  if (!r || r->status != 200) {
    ADD_FAILURE() << path << ": " << (r ? r->body : "no answer");
    return json();
  }
  return json::parse(r->body);
}

TEST(SafetyMeasuresTest, AnOldDatabaseReadsBackWithTheMeasuresNull) {
  TempDir dir;
  ServerProcess server(dir.path());
  WriteOldDatabase(server.db());
  const std::vector<std::string> rows_before = StudyRows(server.db(), 1);
  ASSERT_FALSE(rows_before.empty());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  // Migrated to the newest version, the stored columns untouched.
  EXPECT_GE(QueryInt(server.db(), "PRAGMA user_version"), 7);
  EXPECT_EQ(QueryInt(server.db(),
                     "SELECT COUNT(*) FROM iterations WHERE tet_s IS NULL"),
            16);
  EXPECT_EQ(QueryInt(server.db(),
                     "SELECT COUNT(*) FROM crashes WHERE "
                     "delta_v_front_mps IS NOT NULL"),
            0);

  // summary/1: byte for byte what was written before the measures existed.
  auto s1 = cli->Get("/api/v1/studies/1/summary");
  ASSERT_EQ(s1->status, 200) << s1->body;
  EXPECT_EQ(s1->body, ReadFile(std::string(PLATOONLAB_SOURCE_DIR) +
                               "/tests/testdata/records_v5_summary.json"));
  EXPECT_EQ(s1->body.find("\"ssm\""), std::string::npos);

  // summary/2 says the measures were not recorded, and has none.
  const json s2 = GetJson(*cli, "/api/v1/studies/1/summary?schema=2");
  EXPECT_EQ(s2["schema"], "platoonlab.summary/2");
  ASSERT_EQ(s2["points"].size(), 4u);
  for (const json& p : s2["points"]) {
    const json& m = p["ssm"];
    EXPECT_EQ(m["status"], "not_recorded") << m;
    EXPECT_NE(m["note"].get<std::string>().find("migration 0007"),
              std::string::npos);
    EXPECT_EQ(m["recorded_iterations"], 0);
    EXPECT_EQ(m["unrecorded_iterations"], 4);
    EXPECT_EQ(m["unrecorded_crashes"], p["crashes"]);
    for (const char* k : kIterationMeasures) {
      EXPECT_EQ(m[k]["n"], 0) << k;
      EXPECT_TRUE(m[k]["mean"].is_null()) << k;
    }
    EXPECT_TRUE(m["drac_conflict_probability"].is_null());
  }
  // The records: the new columns null in JSON, empty in CSV.
  const json its = GetJson(*cli, "/api/v1/studies/1/iterations?limit=100");
  ASSERT_EQ(its["iterations"].size(), 16u);
  for (const json& r : its["iterations"]) {
    for (const char* k : kIterationMeasures) {
      ASSERT_TRUE(r.contains(k)) << k;
      EXPECT_TRUE(r[k].is_null()) << k << r;
    }
  }
  const json crashes = GetJson(*cli, "/api/v1/studies/1/crashes?limit=100");
  ASSERT_FALSE(crashes["crashes"].empty());
  for (const json& c : crashes["crashes"]) {
    for (const char* k : kCrashMeasures) EXPECT_TRUE(c[k].is_null()) << k;
  }
  auto csv = cli->Get("/api/v1/studies/1/crashes?format=csv");
  ASSERT_EQ(csv->status, 200);
  const std::string header = csv->body.substr(0, csv->body.find('\n'));
  EXPECT_NE(header.find(",delta_v_front_mps,delta_v_rear_mps,injury_risk"),
            std::string::npos)
      << header;
  const std::string first = csv->body.substr(
      header.size() + 1,
      csv->body.find('\n', header.size() + 1) - header.size() - 1);
  EXPECT_EQ(first.substr(first.size() - 3), ",,,") << first;
  server.Stop();
  // Reading changed nothing of what was stored.
  EXPECT_EQ(StudyRows(server.db(), 1).size(), rows_before.size());
}

TEST(SafetyMeasuresTest, ANewStudysSummary2HasEveryMeasure) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  auto r = cli->Post("/api/v1/studies",
                     R"({"algorithms": ["SD", "DB"], "iterations": 6,
                         "mpr": [0, 0.5], "seed": 3})",
                     "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  const int64_t id = json::parse(r->body)["id"];
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
  const std::string base = "/api/v1/studies/" + std::to_string(id);

  auto s1 = cli->Get((base + "/summary").c_str());
  auto s1b = cli->Get((base + "/summary?schema=1").c_str());
  ASSERT_EQ(s1->status, 200);
  EXPECT_EQ(s1->body, s1b->body);
  EXPECT_EQ(json::parse(s1->body)["schema"], "platoonlab.summary/1");
  EXPECT_EQ(s1->body.find("\"ssm"), std::string::npos);

  auto s2r = cli->Get((base + "/summary?schema=2").c_str());
  ASSERT_EQ(s2r->status, 200);
  EXPECT_NE(s2r->get_header_value("ETag"), s1->get_header_value("ETag"));
  const json s2 = json::parse(s2r->body);
  const json openapi = GetJson(*cli, "/api/v1/openapi.json");
  const auto problems = ValidateSchema(openapi, SchemaRef("Summary"), s2);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_EQ(s2["ssm_params"]["ttc_threshold_s"], 3.0);
  EXPECT_EQ(s2["ssm_params"]["injury_shape"], 4);
  // summary/2 is summary/1 plus "ssm" and "ssm_params".
  json stripped = s2;
  stripped["schema"] = "platoonlab.summary/1";
  stripped.erase("ssm_params");
  for (json& p : stripped["points"]) p.erase("ssm");
  EXPECT_EQ(stripped, json::parse(s1->body));

  const json its = GetJson(*cli, base + "/iterations?limit=100");
  ASSERT_EQ(its["iterations"].size(), 24u);
  for (const json& p : s2["points"]) {
    const json& m = p["ssm"];
    EXPECT_EQ(m["status"], "recorded");
    EXPECT_FALSE(m.contains("note"));
    EXPECT_EQ(m["recorded_iterations"], 6);
    EXPECT_EQ(m["tet_s"]["n"], 6);
    EXPECT_EQ(m["recorded_crashes"], p["crashes"]);
    EXPECT_EQ(m["delta_v_rear_mps"]["n"], p["crashes"]);
    EXPECT_EQ(m["by_car"].size(), p["by_car"].size());
    // The mean of tet_s is the mean of the point's records.
    double sum = 0;
    int n = 0;
    for (const json& it : its["iterations"]) {
      if (it["algorithm"] == p["algorithm"] && it["mpr"] == p["mpr"]) {
        ASSERT_TRUE(it["tet_s"].is_number()) << it;
        sum += it["tet_s"].get<double>();
        ++n;
      }
    }
    ASSERT_EQ(n, 6);
    EXPECT_NEAR(m["tet_s"]["mean"].get<double>(), sum / n, 1e-12 * (1 + sum));
  }
  // The paper's braking platoon is exposed: TTC <= 3 s somewhere at MPR 0.
  EXPECT_GT(s2["points"][0]["ssm"]["tet_s"]["mean"].get<double>(), 0.0);

  // A schema that does not exist: 400 naming it.
  auto bad = cli->Get((base + "/summary?schema=3").c_str());
  std::string why;
  ASSERT_TRUE(IsProblem(bad, 400, &why)) << why;
  EXPECT_EQ(json::parse(bad->body)["errors"][0]["field"], "schema");
}

}  // namespace
}  // namespace platoonlab::testing
