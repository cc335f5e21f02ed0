// kill -9 in the middle of a study, restart, finish: the records and the
// summary are bit-identical to an uninterrupted run (the CLI's, with --db and
// --json).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

// Every iterations and crashes row of one study, as text (SQLite's REAL to text
// is exact: %!.17g), in key order.
std::vector<std::string> Rows(const std::string& db, int64_t study_id) {
  sqlite3* h = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  std::vector<std::string> rows;
  for (
      const char* sql :
      {"SELECT algorithm, mpr_index, iteration, printf('%!.17g', mpr), "
       "stream_seed, layout, "
       "crashes, printf('%!.17g', energy_loss_j), printf('%!.17g', min_gap_m), "
       "printf('%!.17g', min_ttc_s), steps, contacts, solver_solves, "
       "solver_fallbacks, "
       "solver_evaluations FROM iterations WHERE study_id = ?1 "
       "ORDER BY algorithm, mpr_index, iteration",
       "SELECT algorithm, mpr_index, iteration, car, printf('%!.17g', time_s), "
       "printf('%!.17g', impact_speed_mps), printf('%!.17g', energy_loss_j), "
       "striker_type, "
       "struck_type FROM crashes WHERE study_id = ?1 ORDER BY algorithm, "
       "mpr_index, "
       "iteration, car"}) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(h, sql, -1, &st, nullptr), SQLITE_OK)
        << sqlite3_errmsg(h);
    sqlite3_bind_int64(st, 1, study_id);
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::string row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const unsigned char* t = sqlite3_column_text(st, c);
        row += (t ? reinterpret_cast<const char*>(t) : "NULL");
        row += '|';
      }
      rows.push_back(std::move(row));
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(h);
  return rows;
}

TEST(ResumeTest, Kill9MidStudyThenRestartGivesTheUninterruptedResult) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "1"});
  ASSERT_TRUE(server.Start());
  auto cli = server.Client();
  const json body = {{"algorithms", {"SMC", "SD"}},
                     {"mpr", {{"from", 0}, {"to", 1}, {"step", 0.2}}},
                     {"iterations", 3000},
                     {"seed", 2024}};
  auto res = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_EQ(res->status, 201);
  const int64_t id = json::parse(res->body)["id"];
  const std::string path = "/api/v1/studies/" + std::to_string(id);

  // Kill it between 5 % and 80 % done, without warning.
  int progress = 0;
  for (int i = 0; i < 2000 && progress < 5; ++i) {
    auto r = cli->Get(path.c_str());
    if (r && r->status == 200) progress = json::parse(r->body)["progress"];
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  server.Kill9();
  ASSERT_GE(progress, 5);
  ASSERT_LT(progress, 80) << "the study ran too fast to be interrupted";

  ASSERT_TRUE(server.Start());
  cli = server.Client();
  json done = WaitForStudy(*cli, id);
  ASSERT_EQ(done["status"], "successful");
  EXPECT_EQ(done["iterations_done"], 36000);
  EXPECT_NE(server.Log().find("study " + std::to_string(id) + " resumed"),
            std::string::npos);
  auto summary = cli->Get((path + "/summary").c_str());
  ASSERT_TRUE(summary && summary->status == 200);

  // The uninterrupted run: the CLI writes its records to another database.
  std::string out;
  const std::string ref_db = dir.File("ref.sqlite"),
                    ref_json = dir.File("ref.json");
  ASSERT_EQ(
      RunCli(
          "run --algorithms SMC,SD --mpr 0:1:0.2 --iterations 3000 --seed 2024 "
          "--threads 2 --db " +
              ref_db + " --json " + ref_json,
          &out),
      0)
      << out;
  EXPECT_EQ(summary->body, ReadFile(ref_json));
  server.Stop();
  const auto ours = Rows(server.db(), id), theirs = Rows(ref_db, 1);
  ASSERT_GT(ours.size(), 36000u);
  ASSERT_EQ(ours.size(), theirs.size());
  for (size_t i = 0; i < ours.size(); ++i)
    ASSERT_EQ(ours[i], theirs[i]) << "row " << i;
}

}  // namespace
}  // namespace platoonlab::testing
