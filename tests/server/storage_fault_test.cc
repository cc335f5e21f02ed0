// Storage faults outside the process answer 503 with Retry-After (the one
// mapping of Status codes to HTTP), and the server carries on once they pass.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

const char* kStudy =
    R"({"name": "locked", "algorithms": ["SD"], "mpr": [0.5], "iterations": 8, "seed": 1})";

TEST(StorageFaultTest, ALockedDatabaseAnswers503ThenRecovers) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();

  // Another process holds the database's write lock for longer than the
  // server's busy timeout (10 s).
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(server.db().c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr),
            SQLITE_OK);

  auto cli = server.Client();
  cli->set_read_timeout(std::chrono::seconds(30));
  auto res = cli->Post("/api/v1/studies", kStudy, "application/json");
  ASSERT_TRUE(res);
  std::string why;
  EXPECT_TRUE(IsProblem(res, 503, &why))
      << res->status << " " << why << " " << res->body;
  EXPECT_EQ(res->get_header_value("Retry-After"), "2");
  EXPECT_NE(res->body.find("storage error"), std::string::npos) << res->body;

  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(other);

  res = cli->Post("/api/v1/studies", kStudy, "application/json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 201) << res->body;
  const json study =
      WaitForStudy(*cli, json::parse(res->body)["id"].get<int64_t>());
  EXPECT_EQ(study["status"], "successful") << study.dump();
  auto health = cli->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

}  // namespace
}  // namespace platoonlab::testing
