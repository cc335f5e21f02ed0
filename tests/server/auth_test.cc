// Tokens, --auth on/auto, ownership, quotas and fair share between owners.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

constexpr const char* kJson = "application/json";

// `platoonlab token create` prints the token alone on its last line.
std::string CreateToken(const std::string& db, const std::string& user,
                        bool admin = false) {
  std::string out;
  EXPECT_EQ(RunCli("token create --db " + db + " --user " + user +
                       (admin ? " --admin" : ""),
                   &out),
            0)
      << out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out.substr(out.rfind('\n') + 1);
}

const json kSmall = {
    {"algorithms", {"SD"}}, {"mpr", {0.5}}, {"iterations", 10}};

TEST(AuthTest, TokensOwnershipAndRevocation) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--auth", "on"});
  const std::string db = server.db();
  const std::string alice = CreateToken(db, "alice");
  const std::string bob = CreateToken(db, "bob");
  const std::string admin = CreateToken(db, "root", true);
  ASSERT_EQ(alice.rfind("plt_", 0), 0u) << alice;
  ASSERT_NE(alice, bob);
  ASSERT_TRUE(server.Start()) << server.Log();

  std::string why;
  auto anonymous = server.Client();
  auto res = anonymous->Get("/api/v1/studies");
  EXPECT_TRUE(IsProblem(res, 401, &why)) << why;
  EXPECT_EQ(res->get_header_value("WWW-Authenticate"),
            "Bearer realm=\"platoonlab\"");
  EXPECT_TRUE(IsProblem(
      anonymous->Post("/api/v1/studies", kSmall.dump(), kJson), 401, &why));
  EXPECT_TRUE(IsProblem(
      server.Client("plt_not_a_token")->Get("/api/v1/algorithms"), 401, &why));
  httplib::Headers basic = {{"Authorization", "Basic YWxpY2U6eA=="}};
  EXPECT_TRUE(
      IsProblem(anonymous->Get("/api/v1/algorithms", basic), 401, &why));
  // Health, metrics, the OpenAPI document and the dashboard need no token.
  EXPECT_EQ(anonymous->Get("/healthz")->status, 200);
  EXPECT_EQ(anonymous->Get("/api/v1/openapi.json")->status, 200);
  EXPECT_EQ(anonymous->Get("/")->status, 200);

  auto a = server.Client(alice);
  auto b = server.Client(bob);
  res = a->Post("/api/v1/studies", kSmall.dump(), kJson);
  ASSERT_EQ(res->status, 201) << res->body;
  json study = json::parse(res->body);
  EXPECT_EQ(study["owner"], "alice");
  const std::string path = "/api/v1/studies/" + study["id"].dump();
  WaitForStudy(*a, study["id"]);
  // Anyone authenticated reads every study; only the owner or an admin may
  // purge it.
  EXPECT_EQ(b->Get(path.c_str())->status, 200);
  EXPECT_TRUE(IsProblem(b->Delete((path + "?purge=true").c_str()), 403, &why))
      << why;
  EXPECT_EQ(a->Delete((path + "?purge=true").c_str())->status, 200);
  res = b->Post("/api/v1/studies", kSmall.dump(), kJson);
  const std::string bobs =
      "/api/v1/studies/" + json::parse(res->body)["id"].dump();
  EXPECT_EQ(
      server.Client(admin)->Delete((bobs + "?purge=true").c_str())->status,
      200);

  // Only hashes are stored: the token text is nowhere in the database file.
  server.Stop();
  const std::string file = ReadFile(db) + ReadFile(db + "-wal");
  EXPECT_EQ(file.find(alice), std::string::npos);
  std::string list;
  ASSERT_EQ(RunCli("token list --db " + db, &list), 0);
  EXPECT_NE(list.find("alice"), std::string::npos);
  EXPECT_EQ(list.find(alice), std::string::npos);

  // A revoked token is refused.
  std::string out;
  ASSERT_EQ(RunCli("token revoke --db " + db + " --id 1", &out), 0) << out;
  ASSERT_TRUE(server.Start());
  EXPECT_TRUE(
      IsProblem(server.Client(alice)->Get("/api/v1/studies"), 401, &why))
      << why;
  EXPECT_EQ(server.Client(bob)->Get("/api/v1/studies")->status, 200);
}

TEST(AuthTest, AutoIsOffOnLoopbackAndTokenCommandChecksItsArguments) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--auth", "auto"});
  ASSERT_TRUE(server.Start());
  auto res = server.Client()->Post("/api/v1/studies", kSmall.dump(), kJson);
  ASSERT_EQ(res->status, 201);
  EXPECT_EQ(json::parse(res->body)["owner"], "local");
  std::string out;
  EXPECT_EQ(
      RunCli("token create --db " + server.db() + " --user 'bad user'", &out),
      2);
  EXPECT_EQ(RunCli("token create --user x", &out), 2);
  EXPECT_EQ(RunCli("token revoke --db " + server.db() + " --id 99", &out), 1);
  EXPECT_EQ(RunCli("serve --auth maybe", &out), 2);
  EXPECT_NE(out.find("--auth"), std::string::npos);
}

TEST(QuotaTest, IterationsPerStudyAndActiveStudiesPerUser) {
  TempDir dir;
  ServerProcess server(
      dir.path(), {"--max-study-iterations", "1000", "--max-active-studies",
                   "2", "--workers", "1"});
  ASSERT_TRUE(server.Start());
  auto cli = server.Client();
  std::string why;
  // 2 algorithms x 2 MPRs x 251 iterations = 1004 > 1000.
  json big = {
      {"algorithms", {"SD", "DB"}}, {"mpr", {0, 1}}, {"iterations", 251}};
  auto res = cli->Post("/api/v1/studies", big.dump(), kJson);
  ASSERT_TRUE(IsProblem(res, 429, &why)) << why;
  EXPECT_NE(json::parse(res->body)["detail"].get<std::string>().find("1000"),
            std::string::npos);
  big["iterations"] = 250;
  res = cli->Post("/api/v1/studies", big.dump(), kJson);
  ASSERT_EQ(res->status, 201) << res->body;
  WaitForStudy(*cli, json::parse(res->body)["id"]);

  // Two long studies are active (TKED, ~2 s each on the one worker); a third
  // is refused until one ends.
  const json slow = {
      {"algorithms", {"TKED"}}, {"mpr", {0.5}}, {"iterations", 1000}};
  std::vector<int64_t> ids;
  for (int i = 0; i < 2; ++i) {
    res = cli->Post("/api/v1/studies", slow.dump(), kJson);
    ASSERT_EQ(res->status, 201) << res->body;
    ids.push_back(json::parse(res->body)["id"]);
  }
  res = cli->Post("/api/v1/studies", kSmall.dump(), kJson);
  ASSERT_TRUE(IsProblem(res, 429, &why)) << why;
  EXPECT_NE(
      json::parse(res->body)["detail"].get<std::string>().find("limit is 2"),
      std::string::npos);
  ASSERT_EQ(cli->Delete(("/api/v1/studies/" + std::to_string(ids[0])).c_str())
                ->status,
            200);
  EXPECT_EQ(cli->Post("/api/v1/studies", kSmall.dump(), kJson)->status, 201);
  ASSERT_EQ(cli->Delete(("/api/v1/studies/" + std::to_string(ids[1])).c_str())
                ->status,
            200);
}

TEST(FairShareTest, ASmallStudyStartsAtOnceBehindAHugeOne) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--auth", "on", "--workers", "1"});
  const std::string alice = CreateToken(server.db(), "alice");
  const std::string bob = CreateToken(server.db(), "bob");
  ASSERT_TRUE(server.Start());
  auto a = server.Client(alice);
  auto b = server.Client(bob);
  // ~30 s of work for one worker.
  const json huge = {{"algorithms", {"SMC", "SD"}},
                     {"mpr", {0, 0.5, 1}},
                     {"iterations", 150000}};
  auto res = a->Post("/api/v1/studies", huge.dump(), kJson);
  ASSERT_EQ(res->status, 201) << res->body;
  const int64_t huge_id = json::parse(res->body)["id"];
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto t0 = std::chrono::steady_clock::now();
  res = b->Post(
      "/api/v1/studies",
      json({{"algorithms", {"DB"}}, {"mpr", {0.5}}, {"iterations", 640}})
          .dump(),
      kJson);
  ASSERT_EQ(res->status, 201);
  // The huge study is as much slower under a sanitizer as the small one.
  json small = WaitForStudy(*b, json::parse(res->body)["id"],
                            std::chrono::seconds(20) * kSlowdown);
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  EXPECT_EQ(small["status"], "successful");
  EXPECT_LT(waited, 5.0 * kSlowdown);
  json big = json::parse(
      a->Get(("/api/v1/studies/" + std::to_string(huge_id)).c_str())->body);
  EXPECT_EQ(big["status"], "running");
  EXPECT_LT(big["progress"], 50);
  EXPECT_EQ(
      a->Delete(("/api/v1/studies/" + std::to_string(huge_id)).c_str())->status,
      200);
}

}  // namespace
}  // namespace platoonlab::testing
