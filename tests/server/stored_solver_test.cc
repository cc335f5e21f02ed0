// Which TKED solver a study runs (docs/tked.md section 3, "Which solver a
// study runs"): newton is the default of a new study; a study stored while
// lbfgs was the default resumes on lbfgs, bit for bit, whether its
// configuration names the solver or predates the key; a study without TKED
// stores the configuration, records and summary it did before newton was the
// default. The stored studies are databases written by the build before
// (tests/testdata/tked_lbfgs_study.sql, records_v5.sql).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

std::string TestData(const std::string& name) {
  return std::string(PLATOONLAB_SOURCE_DIR) + "/tests/testdata/" + name;
}

// Runs `sql` (a dump, or statements) on the database file at `path`.
void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  const std::string message = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message;
}

// The first column of the first row of `sql` as text ("" when none).
std::string QueryText(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string out;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) ==
      SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0)) {
      out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
}

// The stored TKED study's every record, as the build before wrote them.
std::vector<std::string> StoredLbfgsRows(const TempDir& dir) {
  const std::string path = dir.File("stored.sqlite");
  ExecSql(path, ReadFile(TestData("tked_lbfgs_study.sql")));
  return StudyRows(path, 1);
}

json PostStudy(httplib::Client& cli, const json& body) {
  auto r = cli.Post("/api/v1/studies", body.dump(), "application/json");
  if (!r || r->status != 201) {
    ADD_FAILURE() << body << ": " << (r ? r->body : "no answer");
    return json();
  }
  return json::parse(r->body);
}

// The stored study with its second MPR point (half its iterations) removed,
// as a server that stopped there left it, resumes on the solver it was stored
// with: lbfgs, whether its configuration names it or was stored before the
// key existed (simcore::LegacyParams).
TEST(StoredSolverTest, AHalfDoneLbfgsStudyResumesOnLbfgsBitForBit) {
  for (const bool without_key : {false, true}) {
    SCOPED_TRACE(without_key ? "configuration without tked.algorithm"
                             : "configuration naming lbfgs");
    TempDir dir;
    const std::vector<std::string> stored = StoredLbfgsRows(dir);
    ASSERT_EQ(stored.size(), 12u + static_cast<size_t>(QueryInt(
                                       dir.File("stored.sqlite"),
                                       "SELECT COUNT(*) FROM crashes")));
    ServerProcess server(dir.path(), {"--workers", "1"});
    ExecSql(server.db(), ReadFile(TestData("tked_lbfgs_study.sql")));
    ExecSql(server.db(),
            "DELETE FROM iterations WHERE study_id = 1 AND mpr_index = 1;"
            "DELETE FROM crashes WHERE study_id = 1 AND mpr_index = 1;"
            "DELETE FROM chunks WHERE study_id = 1 AND point_index = 1;"
            "DELETE FROM claims WHERE study_id = 1;"
            "UPDATE studies SET status = 'running', iterations_done = 6, "
            "finished_at = NULL WHERE id = 1;");
    if (without_key) {
      ExecSql(server.db(),
              "UPDATE studies SET config_json = "
              "json_remove(config_json, '$.\"tked.algorithm\"') WHERE id = 1");
      ASSERT_EQ(QueryInt(server.db(),
                         "SELECT instr(config_json, 'tked.algorithm') FROM "
                         "studies WHERE id = 1"),
                0);
    }
    ASSERT_LT(StudyRows(server.db(), 1).size(), stored.size());

    ASSERT_TRUE(server.Start()) << server.Log();
    auto cli = server.Client();
    const json done = WaitForStudy(*cli, 1);
    ASSERT_EQ(done["status"], "successful") << done;
    EXPECT_EQ(done["iterations_done"], 12);
    EXPECT_NE(server.Log().find("study 1 resumed"), std::string::npos);
    auto summary = cli->Get("/api/v1/studies/1/summary");
    ASSERT_TRUE(summary && summary->status == 200);
    EXPECT_EQ(json::parse(summary->body)["config"]["tked.algorithm"], "lbfgs");
    server.Stop();
    EXPECT_EQ(StudyRows(server.db(), 1), stored);
  }
}

// A new TKED study runs newton (other records than the stored lbfgs study's,
// on the same platoons); the same study asking for lbfgs gives the stored
// records bit for bit.
TEST(StoredSolverTest, ANewTkedStudyRunsNewtonAndLbfgsGivesTheFormerBits) {
  TempDir dir;
  const std::vector<std::string> stored = StoredLbfgsRows(dir);
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  json body = {{"algorithms", {"TKED"}},
               {"mpr", {0.3, 0.9}},
               {"iterations", 6},
               {"seed", 7}};
  const json fresh = PostStudy(*cli, body);
  EXPECT_EQ(fresh["config"]["tked.algorithm"], "newton");
  body["params"] = {{"tked.algorithm", "lbfgs"}};
  const json lbfgs = PostStudy(*cli, body);
  EXPECT_EQ(lbfgs["config"]["tked.algorithm"], "lbfgs");
  ASSERT_EQ(WaitForStudy(*cli, fresh["id"])["status"], "successful");
  ASSERT_EQ(WaitForStudy(*cli, lbfgs["id"])["status"], "successful");
  server.Stop();
  const std::vector<std::string> newton_rows =
      StudyRows(server.db(), fresh["id"]);
  ASSERT_FALSE(newton_rows.empty());
  EXPECT_NE(newton_rows, stored);  // at least its solver_evaluations differ
  EXPECT_EQ(StudyRows(server.db(), lbfgs["id"]), stored);
}

// Idempotency-Key: the request that created the stored study, sent again
// after newton became the default, finds its study (it meant lbfgs then); the
// same key with a request that names newton, or another seed, is another
// request.
TEST(StoredSolverTest, AKeyStoredBeforeNewtonReplaysItsLbfgsStudy) {
  TempDir dir;
  ServerProcess server(dir.path());
  ExecSql(server.db(), ReadFile(TestData("tked_lbfgs_study.sql")));
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const httplib::Headers key = {{"Idempotency-Key", "tked-before-newton"}};
  json body = {{"algorithms", {"TKED"}},
               {"mpr", {0.3, 0.9}},
               {"iterations", 6},
               {"seed", 7}};
  auto r = cli->Post("/api/v1/studies", key, body.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Idempotent-Replayed"), "true");
  const json replayed = json::parse(r->body);
  EXPECT_EQ(replayed["id"], 1);
  EXPECT_EQ(replayed["config"]["tked.algorithm"], "lbfgs");

  json newton = body;
  newton["params"] = {{"tked.algorithm", "newton"}};
  r = cli->Post("/api/v1/studies", key, newton.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422) << r->body;
  json other = body;
  other["seed"] = 8;
  r = cli->Post("/api/v1/studies", key, other.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422) << r->body;
  // Under a new key the same body is a new study, on newton.
  r = cli->Post("/api/v1/studies", {{"Idempotency-Key", "after-newton"}},
                body.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(json::parse(r->body)["config"]["tked.algorithm"], "newton");
  EXPECT_EQ(QueryInt(server.db(), "SELECT COUNT(*) FROM studies"), 2);
}

// A study that runs no TKED does not take the new default: its stored
// configuration (and so its request hash, study::RequestHash), its records
// and its summary are those the build before wrote for the same request
// (tests/testdata/records_v5.sql: run --algorithms SD,DB --mpr 0,1
// --iterations 4 --seed 7).
TEST(StoredSolverTest, AStudyWithoutTkedStoresWhatItStoredBefore) {
  TempDir dir;
  const std::string old_db = dir.File("v5.sqlite");
  ExecSql(old_db, ReadFile(TestData("records_v5.sql")));
  const std::string old_config =
      QueryText(old_db, "SELECT config_json FROM studies WHERE id = 1");
  ASSERT_NE(old_config.find("\"tked.algorithm\":\"lbfgs\""), std::string::npos);

  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const json study = PostStudy(*cli, {{"algorithms", {"SD", "DB"}},
                                      {"mpr", {0, 1}},
                                      {"iterations", 4},
                                      {"seed", 7}});
  ASSERT_EQ(WaitForStudy(*cli, study["id"])["status"], "successful");
  auto summary =
      cli->Get(("/api/v1/studies/" + study["id"].dump() + "/summary").c_str());
  ASSERT_TRUE(summary && summary->status == 200);
  EXPECT_EQ(summary->body, ReadFile(TestData("records_v5_summary.json")));
  server.Stop();
  EXPECT_EQ(
      QueryText(server.db(), "SELECT config_json FROM studies WHERE id = " +
                                 study["id"].dump()),
      old_config);
  EXPECT_EQ(StudyRows(server.db(), study["id"]), StudyRows(old_db, 1));

  // The CLI's run writes the same summary.
  std::string out;
  const std::string json_path = dir.File("cli.json");
  ASSERT_EQ(RunCli("run --algorithms SD,DB --mpr 0,1 --iterations 4 --seed 7 "
                   "--threads 1 --json " +
                       json_path,
                   &out),
            0)
      << out;
  EXPECT_EQ(ReadFile(json_path), ReadFile(TestData("records_v5_summary.json")));
}

}  // namespace
}  // namespace platoonlab::testing
