// What an owner keeps, bounded, against a real server (docs/api.md,
// "Quotas"): beyond the stored-data quota POST answers 429 naming the quota,
// the owner's use and the way out; a purge frees it at once; an admin's
// override (platoonlab quota set) counts at the next POST; /limits shows the
// caller's own use; --retention-days purges old dismissed and failed studies;
// a one-iteration study costs at most 4 KiB of database; a study that is not
// the paper's design stores a claims row of a few bytes, and GET /claims
// still answers the full document.
#include <gtest/gtest.h>

#include <ctime>
#include <thread>

#include "server_process.h"
#include "store/migrations.h"
#include "store/sqlite.h"
#include "store/study_store.h"
#include "study/clock.h"
#include "study/study_row.h"

namespace platoonlab::testing {
namespace {

using Clock = std::chrono::steady_clock;

const json kTiny = {{"algorithms", {"SD"}}, {"mpr", {0.5}}, {"iterations", 1}};

httplib::Result Post(httplib::Client& cli, const json& body = kTiny) {
  return cli.Post("/api/v1/studies", body.dump(), "application/json");
}

json Limits(httplib::Client& cli) {
  auto r = cli.Get("/api/v1/limits");
  EXPECT_TRUE(r && r->status == 200);
  return r ? json::parse(r->body) : json();
}

int64_t Submit(httplib::Client& cli, const json& body = kTiny) {
  auto r = Post(cli, body);
  EXPECT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
  return r && r->status == 201 ? json::parse(r->body)["id"].get<int64_t>() : 0;
}

// `platoonlab token create` prints the token alone on its last line.
std::string CreateToken(const std::string& db, const std::string& user) {
  std::string out;
  EXPECT_EQ(RunCli("token create --db " + db + " --user " + user, &out), 0)
      << out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out.substr(out.rfind('\n') + 1);
}

// Waits until the server's log has `text` (or `timeout` passes).
bool LogHas(const ServerProcess& server, const std::string& text,
            std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    if (server.Log().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return server.Log().find(text) != std::string::npos;
}

TEST(QuotaTest, BeyondTheStoredStudiesIs429NamingQuotaUseAndPurge) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--max-stored-studies-per-owner", "3"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();

  json l = Limits(*cli);
  EXPECT_EQ(l["max_stored_studies_per_owner"], 3);
  EXPECT_EQ(l["max_stored_bytes_per_owner"], int64_t{10} << 30);
  EXPECT_EQ(l["stored_studies"], 0);
  EXPECT_EQ(l["stored_bytes"], 0);
  const json openapi = json::parse(cli->Get("/api/v1/openapi.json")->body);
  auto schema_errors = ValidateSchema(openapi, SchemaRef("Limits"), l);
  EXPECT_TRUE(schema_errors.empty()) << schema_errors[0];

  std::vector<int64_t> ids;
  for (int i = 0; i < 3; ++i) {
    ids.push_back(Submit(*cli));
    EXPECT_EQ(WaitForStudy(*cli, ids.back())["status"], "successful");
  }
  l = Limits(*cli);
  EXPECT_EQ(l["stored_studies"], 3);
  const int64_t bytes3 = l["stored_bytes"].get<int64_t>();
  EXPECT_GT(bytes3, 3 * 100);  // each study's row and its one iteration

  // The fourth: 429, the quota, the use and the way out named; not a
  // transient refusal (no Retry-After).
  auto r = Post(*cli);
  std::string why;
  ASSERT_TRUE(IsProblem(r, 429, &why)) << why << " " << r->body;
  EXPECT_FALSE(r->has_header("Retry-After"));
  json p = json::parse(r->body);
  EXPECT_EQ(p["quota"], "max_stored_studies_per_owner");
  EXPECT_EQ(p["limit"], 3);
  EXPECT_EQ(p["stored_studies"], 3);
  EXPECT_EQ(p["stored_bytes"], bytes3);
  const std::string detail = p["detail"];
  EXPECT_NE(detail.find("max_stored_studies_per_owner"), std::string::npos);
  EXPECT_NE(detail.find("3 studies"), std::string::npos) << detail;
  EXPECT_NE(detail.find("purge=true"), std::string::npos) << detail;
  auto problem_errors = ValidateSchema(openapi, SchemaRef("Problem"), p);
  EXPECT_TRUE(problem_errors.empty()) << problem_errors[0];

  // A purge frees it at once: the next POST is accepted.
  auto purged = cli->Delete(
      ("/api/v1/studies/" + std::to_string(ids[0]) + "?purge=true").c_str());
  ASSERT_EQ(purged->status, 200) << purged->body;
  l = Limits(*cli);
  EXPECT_EQ(l["stored_studies"], 2);
  EXPECT_LT(l["stored_bytes"].get<int64_t>(), bytes3);
  EXPECT_GT(Submit(*cli), ids.back());
  // At the quota again.
  EXPECT_TRUE(IsProblem(Post(*cli), 429));
}

TEST(QuotaTest, AnAdminsOverrideCountsAtTheNextPostForThatOwnerOnly) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--auth", "on"});
  const std::string db = server.db();
  const std::string alice = CreateToken(db, "alice");
  const std::string bob = CreateToken(db, "bob");
  ASSERT_TRUE(server.Start()) << server.Log();
  auto a = server.Client(alice);
  auto b = server.Client(bob);
  const int64_t first = Submit(*a);
  WaitForStudy(*a, first);

  // While the server runs: alice may keep 1 study, and no bytes at all for
  // carol.
  std::string out;
  ASSERT_EQ(RunCli("quota set --db " + db + " --user alice --studies 1", &out),
            0)
      << out;
  EXPECT_NE(out.find("alice"), std::string::npos) << out;
  ASSERT_EQ(RunCli("quota set --db " + db + " --user bob --mib 0", &out), 0)
      << out;
  json la = Limits(*a);
  EXPECT_EQ(la["max_stored_studies_per_owner"], 1);
  EXPECT_EQ(la["max_stored_bytes_per_owner"], int64_t{10} << 30);
  EXPECT_EQ(la["stored_studies"], 1);
  EXPECT_GT(la["stored_bytes"].get<int64_t>(), 0);
  json lb = Limits(*b);
  EXPECT_EQ(lb["max_stored_studies_per_owner"], 10000);
  EXPECT_EQ(lb["max_stored_bytes_per_owner"], 0);
  EXPECT_EQ(lb["stored_studies"], 0);

  auto r = Post(*a);
  ASSERT_TRUE(IsProblem(r, 429)) << r->body;
  EXPECT_EQ(json::parse(r->body)["quota"], "max_stored_studies_per_owner");
  EXPECT_EQ(json::parse(r->body)["limit"], 1);
  r = Post(*b);
  ASSERT_TRUE(IsProblem(r, 429)) << r->body;
  EXPECT_EQ(json::parse(r->body)["quota"], "max_stored_bytes_per_owner");
  EXPECT_EQ(json::parse(r->body)["limit"], 0);
  EXPECT_NE(json::parse(r->body)["detail"].get<std::string>().find("bob"),
            std::string::npos);

  // Raised again: accepted.
  ASSERT_EQ(RunCli("quota set --db " + db + " --user alice --studies 2", &out),
            0);
  EXPECT_GT(Submit(*a), first);
  ASSERT_EQ(RunCli("quota show --db " + db + " --user alice", &out), 0);
  EXPECT_NE(out.find("alice\t2\tserver's\t2\t"), std::string::npos) << out;

  // Bad input: exit 2 naming the option.
  EXPECT_EQ(RunCli("quota set --db " + db + " --user alice --studies -1", &out),
            2);
  EXPECT_NE(out.find("--studies"), std::string::npos) << out;
  EXPECT_EQ(RunCli("quota set --db " + db + " --user alice", &out), 2);
  EXPECT_EQ(RunCli("serve --max-stored-mib-per-owner 0", &out), 2);
  EXPECT_NE(out.find("--max-stored-mib-per-owner"), std::string::npos) << out;
  EXPECT_EQ(RunCli("serve --retention-days -3", &out), 2);
  EXPECT_NE(out.find("--retention-days"), std::string::npos) << out;
}

TEST(QuotaTest, RetentionPurgesOldDismissedAndFailedStudies) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--retention-days", "1"});
  // Backdated rows written through the store: failed and dismissed 3 days
  // ago, failed an hour ago.
  const std::string old_time = study::UtcSecondsAgo(3 * 86400.0);
  const std::string recent = study::UtcSecondsAgo(3600.0);
  int64_t old_failed = 0, old_dismissed = 0, recent_failed = 0;
  {
    store::Connection conn;
    ASSERT_TRUE(store::Connection::Open(server.db(), true, &conn).ok());
    ASSERT_TRUE(store::Migrate(conn).ok());
    store::StudyStore st(std::move(conn));
    study::StudySpec spec;
    spec.algorithms = {simcore::Algorithm::kSD};
    spec.mprs = {0.5};
    spec.iterations = 1;
    bool changed = false;
    for (auto [id, when] : {std::pair{&old_failed, old_time},
                            {&old_dismissed, old_time},
                            {&recent_failed, recent}}) {
      ASSERT_TRUE(
          st.InsertStudy(study::NewStudyRow(spec, "local", when), id).ok());
      if (id == &old_dismissed) {
        ASSERT_TRUE(st.Dismiss(*id, when, &changed).ok());
      } else {
        ASSERT_TRUE(st.MarkFailed(*id, "a failure", when).ok());
      }
    }
  }
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  ASSERT_TRUE(LogHas(
      server, "retention: study " + std::to_string(old_failed) + " purged",
      std::chrono::seconds(10)))
      << server.Log();
  ASSERT_TRUE(LogHas(
      server, "retention: study " + std::to_string(old_dismissed) + " purged",
      std::chrono::seconds(10)))
      << server.Log();
  const json l = Limits(*cli);
  EXPECT_EQ(l["stored_studies"], 1);  // the recent failure is kept
  EXPECT_EQ(l["retention_days"], 1);
  EXPECT_EQ(
      server.Log().find("retention: study " + std::to_string(recent_failed)),
      std::string::npos);
  auto kept = cli->Get(("/api/v1/studies/" + std::to_string(recent_failed)));
  EXPECT_EQ(json::parse(kept->body)["status"], "failed");
  EXPECT_EQ(server.Stop(), 0);

  // The sweep runs in the background too: with a retention of ~2.6 s a
  // study cancelled now is purged within seconds, one log line for it.
  ServerProcess quick(dir.path(), {"--retention-days", "0.00003"});
  ASSERT_TRUE(quick.Start()) << quick.Log();
  auto q = quick.Client();
  const int64_t id = Submit(
      *q, {{"algorithms", {"SD"}}, {"mpr", {0.5}}, {"iterations", 100000}});
  ASSERT_EQ(
      q->Delete(("/api/v1/studies/" + std::to_string(id)).c_str())->status,
      200);
  ASSERT_TRUE(LogHas(quick,
                     "retention: study " + std::to_string(id) + " purged",
                     std::chrono::seconds(20)))
      << quick.Log();
  EXPECT_EQ(Limits(*q)["stored_studies"], 0);  // the recent failure too
}

// A one-iteration study that is not the paper's design costs at most 4 KiB of
// database (page_count x page_size over 1,000 of them), its claims row is the
// few bytes of "not_covered", and GET /claims answers the whole document.
TEST(QuotaTest, AOneIterationStudyCostsAtMost4KiB) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--max-active-studies", "1000000"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const int64_t first = Submit(*cli);
  ASSERT_EQ(WaitForStudy(*cli, first)["status"], "successful");
  auto claims =
      cli->Get(("/api/v1/studies/" + std::to_string(first) + "/claims"));
  for (int i = 0; i < 100 && claims->status == 503; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    claims = cli->Get(("/api/v1/studies/" + std::to_string(first) + "/claims"));
  }
  ASSERT_EQ(claims->status, 200) << claims->body;
  const json doc = json::parse(claims->body);
  EXPECT_EQ(doc["schema"], "platoonlab.claims/1");
  ASSERT_EQ(doc["claims"].size(), 14u);
  for (const json& c : doc["claims"]) EXPECT_EQ(c["verdict"], "not_covered");
  EXPECT_EQ(doc["provenance"]["study"], first);
  EXPECT_EQ(doc["provenance"]["mpr"], json::array({0.5}));
  EXPECT_GT(claims->body.size(), 5000u);  // the whole document
  EXPECT_LE(QueryInt(server.db(),
                     "SELECT length(document) FROM claims WHERE study_id = " +
                         std::to_string(first)),
            16);

  const std::string size_sql =
      "SELECT page_count * page_size FROM pragma_page_count(), "
      "pragma_page_size()";
  // Checkpointed sizes: the WAL is folded into the file before each reading.
  auto checkpointed = [&] {
    store::Connection conn;
    EXPECT_TRUE(store::Connection::Open(server.db(), false, &conn).ok());
    EXPECT_TRUE(conn.Exec("PRAGMA wal_checkpoint(PASSIVE)").ok());
    return QueryInt(server.db(), size_sql);
  };
  const int64_t before = checkpointed();
  constexpr int kStudies = 1000;
  std::vector<int64_t> ids;
  for (int i = 0; i < kStudies; ++i) ids.push_back(Submit(*cli));
  ASSERT_EQ(ids.size(), static_cast<size_t>(kStudies));
  ASSERT_EQ(WaitForStudy(*cli, ids.back(), std::chrono::seconds(120))["status"],
            "successful");
  // Every claims row written.
  const auto until = Clock::now() + std::chrono::seconds(60);
  while (QueryInt(server.db(), "SELECT COUNT(*) FROM claims") < kStudies + 1 &&
         Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(QueryInt(server.db(), "SELECT COUNT(*) FROM claims"), kStudies + 1);
  const int64_t after = checkpointed();
  const double per_study = static_cast<double>(after - before) / kStudies;
  std::printf("database growth per one-iteration study: %.0f bytes\n",
              per_study);
  EXPECT_LE(per_study, 4096.0);
}

}  // namespace
}  // namespace platoonlab::testing
