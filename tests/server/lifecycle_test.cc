// Cancel and shutdown interrupt running work, and a chunk that keeps killing
// the process fails its study instead of the server: against a real server
// process running long TKED chunks (64 cars, a 6 s horizon: seconds per
// 8-iteration chunk, each iteration hundreds of steps that each solve an
// optimisation per ICV).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <regex>
#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

using Clock = std::chrono::steady_clock;

json LongTkedStudy(int64_t iterations) {
  return {{"name", "long TKED chunks"},
          {"algorithms", {"TKED"}},
          {"mpr", {1}},
          {"iterations", iterations},
          {"seed", 5},
          {"params",
           {{"platoon.n_vehicles", 64},
            {"tked.horizon_s", 6},
            {"tked.blocks", 12}}}};
}

int64_t Submit(httplib::Client& cli, const json& body) {
  auto res = cli.Post("/api/v1/studies", body.dump(), "application/json");
  EXPECT_TRUE(res && res->status == 201) << (res ? res->body : "no answer");
  return res && res->status == 201 ? json::parse(res->body)["id"].get<int64_t>()
                                   : 0;
}

// Attempts recorded for the study's chunks and not ended (the durable counter
// of migrations/0003_chunk_attempts.sql).
int64_t Attempts(const std::string& db, int64_t id) {
  return QueryInt(db,
                  "SELECT COALESCE(SUM(attempts), 0) FROM chunk_attempts "
                  "WHERE study_id = " +
                      std::to_string(id));
}

// Waits until the study has `n` attempts recorded: its chunk is running.
bool WaitForAttempts(const std::string& db, int64_t id, int64_t n) {
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < deadline) {
    if (Attempts(db, id) >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

double Metric(httplib::Client& cli, const std::string& name) {
  auto res = cli.Get("/metrics");
  if (!res || res->status != 200) return -1;
  std::smatch m;
  const std::regex line("\n" + name + " ([0-9.e+-]+)\n");
  return std::regex_search(res->body, m, line) ? std::stod(m[1]) : -1;
}

TEST(LifecycleTest, DeleteStopsARunningChunkWithinOneSecond) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const int64_t id = Submit(*cli, LongTkedStudy(16));
  ASSERT_TRUE(WaitForAttempts(server.db(), id, 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_GE(Metric(*cli, "platoonlab_chunks_in_flight"), 1);

  const auto start = Clock::now();
  auto res = cli->Delete(("/api/v1/studies/" + std::to_string(id)).c_str());
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  while (Metric(*cli, "platoonlab_chunks_in_flight") != 0 &&
         Clock::now() - start < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(
      Clock::now() - start);
  EXPECT_LT(took.count(), 1000) << "the running chunk was not interrupted";
  // Abandoned on purpose: the attempt is given back (a commit of its own, just
  // after), nothing was committed.
  for (int i = 0; i < 200 && Attempts(server.db(), id) > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(Attempts(server.db(), id), 0);
  EXPECT_EQ(
      QueryInt(server.db(), "SELECT COUNT(*) FROM chunks WHERE study_id = " +
                                std::to_string(id)),
      0);
  EXPECT_EQ(server.Stop(), 0);
}

TEST(LifecycleTest, SigtermDuringALongChunkExitsWithinFiveSecondsUncounted) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const int64_t id = Submit(*cli, LongTkedStudy(64));
  ASSERT_TRUE(WaitForAttempts(server.db(), id, 1));
  std::chrono::milliseconds took{0};
  EXPECT_EQ(server.Stop(&took), 0) << server.Log();
  EXPECT_LT(took.count(), 5000) << server.Log();
  // A clean shutdown does not count: whatever was running was either
  // committed within the grace period or abandoned and given back.
  EXPECT_EQ(Attempts(server.db(), id), 0);

  // After the restart the study goes on where the ledger says.
  ASSERT_TRUE(server.Start()) << server.Log();
  EXPECT_NE(server.Log().find("study " + std::to_string(id) + " resumed"),
            std::string::npos);
  ASSERT_TRUE(WaitForAttempts(server.db(), id, 1));
  EXPECT_EQ(server.Stop(&took), 0);
  EXPECT_LT(took.count(), 5000);
}

TEST(LifecycleTest, SigtermDuringStartUpIsHonoured) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();  // creates the database
  ASSERT_EQ(server.Stop(), 0);

  // Another process holds the write lock: the start-up waits in its
  // migration transaction (busy timeout 10 s) when the signal comes.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(server.db().c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr),
            SQLITE_OK);
  server.Spawn();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::chrono::milliseconds took{0};
  EXPECT_EQ(server.Stop(&took), 0) << server.Log();
  EXPECT_LT(took.count(), 5000) << server.Log();
  EXPECT_NE(server.Log().find("during start-up"), std::string::npos)
      << server.Log();
  EXPECT_EQ(server.Log().find("dashboard at"), std::string::npos);
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  ASSERT_TRUE(server.Start()) << server.Log();  // and it starts again
}

TEST(LifecycleTest, AChunkThatKillsTheProcessThreeTimesFailsItsStudy) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "2"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  const int64_t id = Submit(*cli, LongTkedStudy(8));  // one chunk
  // An innocent study whose chunks run beside it when the process dies: after
  // a restart every chunk that was running runs alone, so only the guilty one
  // gathers attempts.
  const int64_t innocent = Submit(*cli, {{"algorithms", {"SD"}},
                                         {"mpr", {0, 0.5}},
                                         {"iterations", 3200},
                                         {"seed", 8}});
  for (int attempt = 1; attempt <= 3; ++attempt) {
    // The attempt is on disk before the chunk runs; the process dies in it.
    ASSERT_TRUE(WaitForAttempts(server.db(), id, attempt)) << server.Log();
    server.Kill9();
    ASSERT_EQ(Attempts(server.db(), id), attempt);
    ASSERT_TRUE(server.Start()) << server.Log();
  }
  cli = server.Client();
  const json study = WaitForStudy(*cli, id, std::chrono::seconds(10));
  ASSERT_EQ(study["status"], "failed") << study.dump();
  const std::string error = study["error"];
  EXPECT_NE(error.find("chunk TKED at MPR 1, iterations 0..7"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("3 times"), std::string::npos) << error;
  const json other_study = WaitForStudy(*cli, innocent);
  EXPECT_EQ(other_study["status"], "successful") << other_study.dump();
  EXPECT_EQ(other_study["iterations_done"], 6400);

  // The server itself is fine: healthy, and it runs other studies.
  auto health = cli->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  const int64_t other = Submit(
      *cli, {{"algorithms", {"SD"}}, {"mpr", {0.5}}, {"iterations", 64}});
  EXPECT_EQ(WaitForStudy(*cli, other)["status"], "successful");
}

}  // namespace
}  // namespace platoonlab::testing
