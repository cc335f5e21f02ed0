// The incremental summary under kill -9: a sweep study is polled (summary/1
// and summary/2) while it runs, so that its aggregates extend from the
// committed chunks, killed without warning, restarted and polled again until
// it is done; its summaries then equal the CLI's `run --json` (and
// `--json-schema 2`) byte for byte, and so do a cold rebuild's (a third
// start, whose cache is empty).
#include <gtest/gtest.h>

#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

constexpr char kKey[] = "hv.reaction_time_s.mean";

// Polls both summaries until the study is `until` percent done (or done).
int PollSummaries(httplib::Client& cli, const std::string& path, int until) {
  int progress = 0;
  for (int i = 0; i < 20000 && progress < until; ++i) {
    auto r = cli.Get(path.c_str());
    if (r && r->status == 200) {
      const json s = json::parse(r->body);
      progress = s["progress"];
      if (s["status"] != "running" && s["status"] != "accepted") break;
    }
    for (const char* q : {"/summary", "/summary?schema=2"})
      (void)cli.Get((path + q).c_str());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return progress;
}

TEST(SummaryResumeTest, PolledThroughKill9EqualsTheCliAndTheColdRebuild) {
  TempDir dir;
  ServerProcess server(dir.path(), {"--workers", "2"});
  ASSERT_TRUE(server.Start());
  auto cli = server.Client();
  const json body = {
      {"algorithms", {"SD", "DB"}},
      {"mpr", {0, 0.5, 1}},
      {"iterations", 2000},
      {"seed", 99},
      {"sweep", {{{"key", kKey}, {"from", 0.8}, {"to", 1.4}, {"step", 0.6}}}}};
  auto res = cli->Post("/api/v1/studies", body.dump(), "application/json");
  ASSERT_EQ(res->status, 201) << res->body;
  const int64_t id = json::parse(res->body)["id"];
  const std::string path = "/api/v1/studies/" + std::to_string(id);

  const int progress = PollSummaries(*cli, path, 10);
  server.Kill9();
  ASSERT_GE(progress, 10);
  ASSERT_LT(progress, 90) << "the study ran too fast to be interrupted";

  ASSERT_TRUE(server.Start());
  cli = server.Client();
  (void)PollSummaries(*cli, path, 101);
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
  std::string ours[2];
  for (int schema = 1; schema <= 2; ++schema) {
    auto s =
        cli->Get((path + "/summary?schema=" + std::to_string(schema)).c_str());
    ASSERT_TRUE(s && s->status == 200);
    ours[schema - 1] = s->body;
  }
  server.Stop();

  // A cold rebuild: a new process, nothing cached.
  ASSERT_TRUE(server.Start());
  cli = server.Client();
  for (int schema = 1; schema <= 2; ++schema) {
    auto s =
        cli->Get((path + "/summary?schema=" + std::to_string(schema)).c_str());
    ASSERT_TRUE(s && s->status == 200);
    EXPECT_EQ(s->body, ours[schema - 1]) << "summary/" << schema;
  }
  server.Stop();

  // The uninterrupted run.
  for (int schema = 1; schema <= 2; ++schema) {
    std::string out;
    const std::string ref = dir.File("ref" + std::to_string(schema) + ".json");
    ASSERT_EQ(RunCli("run --algorithms SD,DB --mpr 0,0.5,1 --iterations 2000 "
                     "--seed 99 --sweep " +
                         std::string(kKey) + "=0.8:1.4:0.6 --json " + ref +
                         " --json-schema " + std::to_string(schema),
                     &out),
              0)
        << out;
    EXPECT_EQ(ours[schema - 1], ReadFile(ref)) << "summary/" << schema;
  }
}

}  // namespace
}  // namespace platoonlab::testing
