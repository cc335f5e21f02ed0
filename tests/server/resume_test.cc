// kill -9 in the middle of a study, restart, finish: the records and the
// summary are bit-identical to an uninterrupted run (the CLI's, with --db and
// --json).
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

// Kills the server with SIGKILL once the study at `path` is 5 % done, and
// checks that it was not 80 % done yet.
void Kill9Between5And80Percent(ServerProcess& server, const std::string& path) {
  auto cli = server.Client();
  int progress = 0;
  for (int i = 0; i < 2000 && progress < 5; ++i) {
    auto r = cli->Get(path.c_str());
    if (r && r->status == 200) progress = json::parse(r->body)["progress"];
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  server.Kill9();
  ASSERT_GE(progress, 5);
  ASSERT_LT(progress, 80) << "the study ran too fast to be interrupted";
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
  ASSERT_NO_FATAL_FAILURE(Kill9Between5And80Percent(server, path));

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
  const auto ours = StudyRows(server.db(), id), theirs = StudyRows(ref_db, 1);
  ASSERT_GT(ours.size(), 36000u);
  ASSERT_EQ(ours.size(), theirs.size());
  for (size_t i = 0; i < ours.size(); ++i)
    ASSERT_EQ(ours[i], theirs[i]) << "row " << i;
}

}  // namespace
}  // namespace platoonlab::testing

namespace platoonlab::testing {
namespace {

// A study with a lead profile (docs/model.md section 11.4) and an ICV
// placement: the profile is stored with the study, read back when the server
// resumes it after kill -9, and the result is the CLI's with the same profile
// as CSV (--lead-profile), byte for byte.
TEST(ResumeTest, ALeadProfileIsStoredWithTheStudyAndResumes) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "1"});
  ASSERT_TRUE(server.Start());
  auto cli = server.Client();
  const json body = {
      {"algorithms", {"SD"}},
      {"mpr", {{"from", 0}, {"to", 1}, {"step", 0.2}}},
      {"iterations", 3000},
      {"seed", 77},
      {"params", {{"lead.manoeuvre", "profile"}, {"icv.placement", "back"}}},
      {"lead_profile", {{"t_s", {0, 1, 3}}, {"a_mps2", {-2, -6, -6}}}}};
  auto res = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_EQ(res->status, 201) << res->body;
  const json created = json::parse(res->body);
  EXPECT_EQ(created["config"]["lead_profile"], body["lead_profile"]);
  EXPECT_EQ(created["config"]["icv.placement"], "back");
  const int64_t id = created["id"];
  const std::string path = "/api/v1/studies/" + std::to_string(id);

  ASSERT_NO_FATAL_FAILURE(Kill9Between5And80Percent(server, path));

  ASSERT_TRUE(server.Start());
  cli = server.Client();
  json done = WaitForStudy(*cli, id);
  ASSERT_EQ(done["status"], "successful");
  EXPECT_EQ(done["config"]["lead_profile"], body["lead_profile"]);
  auto summary = cli->Get((path + "/summary").c_str());
  ASSERT_TRUE(summary && summary->status == 200);

  {
    std::ofstream csv(dir.File("profile.csv"));
    csv << "t_s,a_mps2\n0,-2\n1,-6\n3,-6\n";
  }
  std::string out;
  const std::string ref_json = dir.File("ref.json");
  ASSERT_EQ(RunCli("run --algorithms SD --mpr 0:1:0.2 --iterations 3000 "
                   "--seed 77 --threads 2 --set lead.manoeuvre=profile "
                   "--set icv.placement=back --lead-profile " +
                       dir.File("profile.csv") + " --json " + ref_json,
                   &out),
            0)
      << out;
  EXPECT_EQ(summary->body, ReadFile(ref_json));
  server.Stop();
}

}  // namespace
}  // namespace platoonlab::testing

// ---- sweep and sensitivity studies killed mid-run (issue 20) ----

namespace platoonlab::testing {
namespace {

// A 2-key sweep study (an integer key among them), killed with SIGKILL
// mid-run and resumed: its records are the uninterrupted CLI run's, row for
// row, and its summary the CLI's, byte for byte.
TEST(ResumeTest, ASweepStudyKilledMidRunResumesToTheUninterruptedRecords) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "1"});
  ASSERT_TRUE(server.Start());
  auto cli = server.Client();
  const json body = {
      {"algorithms", {"SD"}},
      {"mpr", {0, 0.5}},
      {"iterations", 2500},
      {"seed", 31},
      {"sweep",
       {{{"key", "hv.reaction_time_s.mean"}, {"values", {0.9, 1.3}}},
        {{"key", "icv.comm_delay_steps"}, {"values", {0, 2}}}}}};
  auto res = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_EQ(res->status, 201) << res->body;
  const int64_t id = json::parse(res->body)["id"];
  const std::string path = "/api/v1/studies/" + std::to_string(id);

  ASSERT_NO_FATAL_FAILURE(Kill9Between5And80Percent(server, path));

  ASSERT_TRUE(server.Start());
  cli = server.Client();
  const json done = WaitForStudy(*cli, id);
  ASSERT_EQ(done["status"], "successful");
  EXPECT_EQ(done["iterations_done"], 8 * 2500);
  EXPECT_NE(server.Log().find("study " + std::to_string(id) + " resumed"),
            std::string::npos);
  auto summary = cli->Get((path + "/summary").c_str());
  ASSERT_TRUE(summary && summary->status == 200);

  std::string out;
  const std::string ref_db = dir.File("ref.sqlite"),
                    ref_json = dir.File("ref.json");
  ASSERT_EQ(
      RunCli("run --algorithms SD --mpr 0,0.5 --iterations 2500 --seed 31 "
             "--sweep hv.reaction_time_s.mean=0.9,1.3 "
             "--sweep icv.comm_delay_steps=0,2 --threads 2 --db " +
                 ref_db + " --json " + ref_json,
             &out),
      0)
      << out;
  EXPECT_EQ(summary->body, ReadFile(ref_json));
  server.Stop();
  const auto ours = StudyRows(server.db(), id), theirs = StudyRows(ref_db, 1);
  ASSERT_GT(ours.size(), 8u * 2500u);
  ASSERT_EQ(ours.size(), theirs.size());
  for (size_t i = 0; i < ours.size(); ++i)
    ASSERT_EQ(ours[i], theirs[i]) << "row " << i;
}

// A sensitivity study killed mid-run and resumed: its records are those of
// the same study run without interruption, and its document is the CLI's.
TEST(ResumeTest,
     ASensitivityStudyKilledMidRunResumesToTheUninterruptedRecords) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "1"});
  ASSERT_TRUE(server.Start());
  auto cli = server.Client();
  const json body = {
      {"kind", "sensitivity"},
      {"algorithm", "SD"},
      {"mpr", 0.5},
      {"iterations", 4000},
      {"seed", 12},
      {"keys", {"hv.reaction_time_s.mean", "icv.comm_delay_steps"}}};
  auto res = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_EQ(res->status, 201) << res->body;
  const int64_t id = json::parse(res->body)["id"];
  const std::string path = "/api/v1/studies/" + std::to_string(id);

  ASSERT_NO_FATAL_FAILURE(Kill9Between5And80Percent(server, path));

  ASSERT_TRUE(server.Start());
  cli = server.Client();
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
  EXPECT_NE(server.Log().find("study " + std::to_string(id) + " resumed"),
            std::string::npos);
  auto doc = cli->Get((path + "/sensitivity").c_str());
  ASSERT_TRUE(doc && doc->status == 200);
  // The same study again, uninterrupted.
  res = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_EQ(res->status, 201) << res->body;
  const int64_t ref = json::parse(res->body)["id"];
  ASSERT_EQ(WaitForStudy(*cli, ref)["status"], "successful");

  std::string out;
  ASSERT_EQ(RunCli("sensitivity --algorithm SD --mpr 0.5 --iterations 4000 "
                   "--seed 12 --threads 2 --keys "
                   "hv.reaction_time_s.mean,icv.comm_delay_steps --out " +
                       dir.path(),
                   &out),
            0)
      << out;
  json ours = json::parse(doc->body),
       theirs = json::parse(ReadFile(dir.File("sensitivity.json")));
  for (const char* k : {"provenance", "partial", "progress", "study"}) {
    ours.erase(k);
    theirs.erase(k);
  }
  EXPECT_EQ(ours, theirs);
  server.Stop();
  const auto a = StudyRows(server.db(), id), b = StudyRows(server.db(), ref);
  ASSERT_GT(a.size(), 5u * 4000u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "row " << i;
}

}  // namespace
}  // namespace platoonlab::testing
