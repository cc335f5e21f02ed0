// GET /api/v1/studies/{id}/claims against a real server process: a successful
// study's claims are computed once when it finishes, stored in the claims
// table and served from there (the same bytes, across requests and restarts);
// a study that covers no claim answers all not_covered; a study that is not
// successful gets a 409 problem naming its status.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdio>
#include <set>
#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

// git rev-parse HEAD of the source tree; empty outside a git checkout.
std::string HeadCommit() {
  FILE* f = popen(
      "git -C '" PLATOONLAB_SOURCE_DIR "' rev-parse HEAD 2>/dev/null", "r");
  if (!f) return "";
  char buf[64] = {0};
  const size_t n = fread(buf, 1, sizeof buf - 1, f);
  pclose(f);
  std::string s(buf, n);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s.size() == 40 ? s : "";
}

constexpr const char* kJson = "application/json";

// The stored document of `study_id`, or "" when there is none.
std::string StoredClaims(const std::string& db, int64_t study_id) {
  sqlite3* h = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(
      sqlite3_prepare_v2(h, "SELECT document FROM claims WHERE study_id = ?1",
                         -1, &st, nullptr),
      SQLITE_OK)
      << sqlite3_errmsg(h);
  sqlite3_bind_int64(st, 1, study_id);
  std::string doc;
  if (sqlite3_step(st) == SQLITE_ROW)
    doc = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  sqlite3_close(h);
  return doc;
}

void Exec(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK)
      << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(h);
}

size_t Occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos;
       at = text.find(what, at + 1))
    ++n;
  return n;
}

class ClaimsTest : public ::testing::Test {
 protected:
  void StartServer() {
    server_ = std::make_unique<ServerProcess>(dir_.path());
    ASSERT_TRUE(server_->Start()) << server_->Log();
    cli_ = server_->Client();
    auto res = cli_->Get("/api/v1/openapi.json");
    ASSERT_TRUE(res && res->status == 200);
    openapi_ = json::parse(res->body);
  }

  int64_t Submit(const json& body) {
    auto res = cli_->Post("/api/v1/studies", body.dump(), kJson);
    EXPECT_TRUE(res && res->status == 201) << (res ? res->body : "no answer");
    if (!res || res->status != 201) return 0;
    return json::parse(res->body)["id"];
  }

  static std::string ClaimsPath(int64_t id) {
    return "/api/v1/studies/" + std::to_string(id) + "/claims";
  }

  // Polls /claims of a successful study through the moment (503) between its
  // last chunk and its stored claims; the 200 answer.
  httplib::Result WaitForClaims(int64_t id) {
    const auto end =
        std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (true) {
      auto res = cli_->Get(ClaimsPath(id).c_str());
      if (!res || res->status != 503 || std::chrono::steady_clock::now() > end)
        return res;
      EXPECT_TRUE(IsProblem(res, 503));
      EXPECT_FALSE(res->get_header_value("Retry-After").empty());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<httplib::Client> cli_;
  json openapi_;
};

TEST_F(ClaimsTest, AFinishedStudysClaimsAreComputedOnceStoredAndServed) {
  StartServer();
  // DB, SD, SMC at the MPRs claims 1, 3, 7, 9, 10-14 compare; no TKED.
  const int64_t id = Submit({{"algorithms", {"DB", "SD", "SMC"}},
                             {"mpr", {0, 0.1, 0.2, 0.5, 0.8, 1}},
                             {"iterations", 100},
                             {"seed", 5}});
  ASSERT_GT(id, 0);
  json done = WaitForStudy(*cli_, id);
  ASSERT_EQ(done["status"], "successful") << done.dump();
  auto res = WaitForClaims(id);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), kJson);
  const json doc = json::parse(res->body);
  auto errors = ValidateSchema(openapi_, SchemaRef("Claims"), doc);
  EXPECT_TRUE(errors.empty()) << errors[0];
  EXPECT_EQ(doc["schema"], "platoonlab.claims/1");
  EXPECT_EQ(doc["provenance"]["study"], id);
  EXPECT_EQ(doc["provenance"]["seed"], 5);
  EXPECT_EQ(doc["provenance"]["iterations"], 100);
  EXPECT_EQ(doc["provenance"]["config"], done["config"]);
  // The commit the server was built from, as reproduce's claims.json names
  // it ("<sha>" or "<sha>-dirty").
  EXPECT_EQ(doc["provenance"]["version"], "0.1.0");
  const std::string head = HeadCommit();
  if (!head.empty()) {
    ASSERT_TRUE(doc["provenance"]["git_commit"].is_string())
        << doc["provenance"].dump();
    EXPECT_EQ(doc["provenance"]["git_commit"].get<std::string>().substr(0, 40),
              head);
  }

  ASSERT_EQ(doc["claims"].size(), 14u);
  std::set<std::string> ids, covered;
  for (const json& c : doc["claims"]) {
    const std::string cid = c["id"];
    ids.insert(cid);
    if (c["verdict"] != "not_covered") covered.insert(cid);
    // Claims 2, 4, 5, 6, 8 name TKED, which this study did not run.
    if (std::set<std::string>{"2", "4", "5", "6", "8"}.count(cid)) {
      EXPECT_EQ(c["verdict"], "not_covered") << c.dump();
    }
  }
  EXPECT_EQ(ids.size(), 14u);
  // DB from MPR 0 to 0.1, SD across the MPRs, the level: decided here.
  for (const char* cid : {"1", "13", "14"})
    EXPECT_TRUE(covered.count(cid)) << "claim " << cid;
  EXPECT_EQ(doc["claims"][13]["verdict"], "info");

  // Served from the claims table: the same bytes as stored, the same answer
  // for every request, computed once.
  const std::string stored = StoredClaims(server_->db(), id);
  EXPECT_EQ(res->body, stored);
  for (int i = 0; i < 3; ++i) {
    auto again = cli_->Get(ClaimsPath(id).c_str());
    ASSERT_TRUE(again && again->status == 200);
    EXPECT_EQ(again->body, stored);
  }
  httplib::Headers h = {{"If-None-Match", res->get_header_value("ETag")}};
  auto cached = cli_->Get(ClaimsPath(id).c_str(), h);
  ASSERT_TRUE(cached);
  EXPECT_EQ(cached->status, 304);
  const std::string checked =
      "claims of study " + std::to_string(id) + " checked";
  EXPECT_EQ(Occurrences(server_->Log(), checked), 1u) << server_->Log();

  // A study that finished without its claims (a database from before the
  // claims table, or a crash right after the last chunk) gets them at the
  // next start: the same document.
  ASSERT_EQ(server_->Stop(), 0);
  Exec(server_->db(), "DELETE FROM claims");
  StartServer();
  auto rebuilt = WaitForClaims(id);
  ASSERT_TRUE(rebuilt);
  ASSERT_EQ(rebuilt->status, 200) << rebuilt->body;
  EXPECT_EQ(rebuilt->body, stored);
  EXPECT_EQ(Occurrences(server_->Log(), checked), 1u) << server_->Log();

  // Purging the study's records deletes its claims too.
  auto purged = cli_->Delete(
      ("/api/v1/studies/" + std::to_string(id) + "?purge=true").c_str());
  ASSERT_TRUE(purged && purged->status == 200) << purged->body;
  EXPECT_EQ(StoredClaims(server_->db(), id), "");
  auto gone = cli_->Get(ClaimsPath(id).c_str());
  EXPECT_TRUE(IsProblem(gone, 409));
}

TEST_F(ClaimsTest, AStudyThatCoversNoClaimIsAllNotCovered) {
  StartServer();
  // One algorithm at one MPR: every claim compares algorithms or MPRs.
  const int64_t id =
      Submit({{"algorithms", {"SD"}}, {"mpr", {0.3}}, {"iterations", 30}});
  ASSERT_GT(id, 0);
  ASSERT_EQ(WaitForStudy(*cli_, id)["status"], "successful");
  auto res = WaitForClaims(id);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const json doc = json::parse(res->body);
  ASSERT_EQ(doc["claims"].size(), 14u);
  for (const json& c : doc["claims"]) {
    EXPECT_EQ(c["verdict"], "not_covered") << c.dump();
    EXPECT_TRUE(c["evidence"]["summary"].is_string()) << c.dump();
  }
  // Stored as a word, not as the document; served whole, with the study's
  // provenance, the same bytes at every request.
  EXPECT_EQ(StoredClaims(server_->db(), id), "not_covered");
  EXPECT_EQ(doc["provenance"]["study"], id);
  EXPECT_EQ(doc["provenance"]["mpr"], json::array({0.3}));
  EXPECT_EQ(doc["provenance"]["iterations"], 30);
  EXPECT_TRUE(doc["provenance"]["config"].is_object());
  auto again = cli_->Get(ClaimsPath(id).c_str());
  ASSERT_TRUE(again && again->status == 200);
  EXPECT_EQ(again->body, res->body);
}

TEST_F(ClaimsTest, AStudyThatIsNotSuccessfulAnswersAConflictNamingItsStatus) {
  StartServer();
  std::string why;
  EXPECT_TRUE(IsProblem(cli_->Get(ClaimsPath(999).c_str()), 404, &why)) << why;
  // TKED iterations take milliseconds: this study runs for seconds.
  const int64_t id =
      Submit({{"algorithms", {"TKED"}}, {"mpr", {0.5}}, {"iterations", 2000}});
  ASSERT_GT(id, 0);
  auto res = cli_->Get(ClaimsPath(id).c_str());
  ASSERT_TRUE(IsProblem(res, 409, &why)) << why;
  const std::string detail = json::parse(res->body)["detail"];
  EXPECT_TRUE(detail.find("is accepted") != std::string::npos ||
              detail.find("is running") != std::string::npos)
      << detail;
  auto cancelled =
      cli_->Delete(("/api/v1/studies/" + std::to_string(id)).c_str());
  ASSERT_TRUE(cancelled && cancelled->status == 200);
  res = cli_->Get(ClaimsPath(id).c_str());
  ASSERT_TRUE(IsProblem(res, 409, &why)) << why;
  EXPECT_NE(
      json::parse(res->body)["detail"].get<std::string>().find("is dismissed"),
      std::string::npos)
      << res->body;
  EXPECT_EQ(StoredClaims(server_->db(), id), "");
}

}  // namespace
}  // namespace platoonlab::testing
