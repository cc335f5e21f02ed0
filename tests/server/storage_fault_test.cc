// Storage faults outside the process answer 503 with Retry-After (the one
// mapping of Status codes to HTTP), pause the work of running studies instead
// of failing it (/healthz: 503 degraded), and the server carries on by itself
// once they pass, with records bit-identical to an uninterrupted run.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

using Clock = std::chrono::steady_clock;

// The CLI's run of the same study: its summary document and its records.
void ExpectSameAsCli(ServerProcess& server, httplib::Client& cli, int64_t id,
                     const std::string& cli_args, const TempDir& dir) {
  auto summary =
      cli.Get(("/api/v1/studies/" + std::to_string(id) + "/summary").c_str());
  ASSERT_TRUE(summary && summary->status == 200);
  std::string out;
  const std::string ref_db = dir.File("ref.sqlite"),
                    ref_json = dir.File("ref.json");
  ASSERT_EQ(RunCli("run " + cli_args + " --threads 2 --db " + ref_db +
                       " --json " + ref_json,
                   &out),
            0)
      << out;
  EXPECT_EQ(summary->body, ReadFile(ref_json));
  const auto ours = StudyRows(server.db(), id), theirs = StudyRows(ref_db, 1);
  ASSERT_GT(ours.size(), 0u);
  ASSERT_EQ(ours.size(), theirs.size());
  for (size_t i = 0; i < ours.size(); ++i)
    ASSERT_EQ(ours[i], theirs[i]) << "row " << i;
}

// Polls /healthz until it answers `status`; its last answer.
httplib::Result WaitForHealth(httplib::Client& cli, int status,
                              std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    auto res = cli.Get("/healthz");
    if ((res && res->status == status) || Clock::now() > deadline) return res;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

json GetStudy(httplib::Client& cli, int64_t id) {
  auto res = cli.Get(("/api/v1/studies/" + std::to_string(id)).c_str());
  return res && res->status == 200 ? json::parse(res->body) : json();
}

// Waits until the study has committed something.
void WaitForProgress(httplib::Client& cli, int64_t id) {
  for (int i = 0; i < 3000; ++i) {
    const json st = GetStudy(cli, id);
    if (st.is_object() && st["iterations_done"].get<int64_t>() > 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// While degraded: the study stays running with its progress frozen, reads
// still answer, /metrics counts the fault.
void ExpectPaused(httplib::Client& cli, int64_t id, const std::string& kind) {
  const json before = GetStudy(cli, id);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const json after = GetStudy(cli, id);
  ASSERT_TRUE(after.is_object()) << "reads must not fail";
  EXPECT_EQ(after["status"], "running") << after.dump();
  EXPECT_EQ(after["iterations_done"], before["iterations_done"]);
  const std::string base = "/api/v1/studies/" + std::to_string(id);
  auto page = cli.Get((base + "/iterations?limit=5").c_str());
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200) << page->body;
  auto summary = cli.Get((base + "/summary").c_str());
  ASSERT_TRUE(summary);
  EXPECT_EQ(summary->status, 200) << summary->body;
  auto metrics = cli.Get("/metrics");
  ASSERT_TRUE(metrics && metrics->status == 200);
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(metrics->body, m,
                        std::regex("platoonlab_storage_faults_total\\{kind=\"" +
                                   kind + "\"\\} (\\d+)")))
      << metrics->body;
  EXPECT_GT(std::stoll(m[1]), 0);
  EXPECT_NE(metrics->body.find("platoonlab_storage_degraded 1"),
            std::string::npos);
}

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

TEST(StorageFaultTest, ALockHeldPastTheBusyTimeoutPausesWorkThenItResumes) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  // dt 10 ms in the release build: ten times the steps, so that the study is
  // still being written when the lock is taken, on a quiet machine too (about
  // 3 s of work). Under TSan the default 100 ms is as slow.
  const std::string dt = kThreadSanitizer ? "0.1" : "0.01";
  auto res = cli->Post("/api/v1/studies",
                       R"({"algorithms": ["SD"], "mpr": [0, 1],
                           "iterations": 6000, "seed": 77,
                           "params": {"time.dt_s": )" +
                           dt + "}}",
                       "application/json");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
  const int64_t id = json::parse(res->body)["id"];
  WaitForProgress(*cli, id);

  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(server.db().c_str(), &other), SQLITE_OK);
  sqlite3_busy_timeout(other, 5000);  // the server's writer is busy too
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr),
            SQLITE_OK);
  // The writer waits out its busy timeout (10 s), then reports the fault.
  auto health = WaitForHealth(*cli, 503, std::chrono::seconds(30));
  ASSERT_TRUE(health && health->status == 503);
  const json h = json::parse(health->body);
  EXPECT_EQ(h["status"], "degraded");
  EXPECT_EQ(h["reason"], "database locked");
  EXPECT_EQ(health->get_header_value("Retry-After"), "2");
  ExpectPaused(*cli, id, "locked");
  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(other);

  const json done = WaitForStudy(*cli, id);
  ASSERT_EQ(done["status"], "successful") << done.dump();
  health = cli->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  ExpectSameAsCli(server, *cli, id,
                  "--algorithms SD --mpr 0,1 --iterations 6000 --seed 77 "
                  "--set time.dt_s=" +
                      dt,
                  dir);
}

// Faults injected under SQLite (store/fault_vfs.h): failing writes, then
// failing fsyncs, of the database and its WAL.
TEST(StorageFaultTest, InjectedIoErrorsPauseWorkThenItResumesIdentical) {
  TempDir dir;
  const std::string control = dir.File("fault");
  setenv("PLATOONLAB_FAULT_FILE", control.c_str(), 1);
  ServerProcess server(dir.path());
  const bool started = server.Start();
  unsetenv("PLATOONLAB_FAULT_FILE");
  ASSERT_TRUE(started) << server.Log();
  auto cli = server.Client();
  auto res = cli->Post("/api/v1/studies",
                       R"({"algorithms": ["SD"], "mpr": [0.5, 1],
                           "iterations": 5000, "seed": 12})",
                       "application/json");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
  const int64_t id = json::parse(res->body)["id"];
  WaitForProgress(*cli, id);

  for (const char* fault : {"xWrite IOERR", "xSync IOERR"}) {
    std::ofstream(control) << fault << "\n";
    auto health = WaitForHealth(*cli, 503, std::chrono::seconds(30));
    ASSERT_TRUE(health && health->status == 503) << fault;
    EXPECT_EQ(json::parse(health->body)["reason"], "I/O error") << fault;
    ExpectPaused(*cli, id, "io");
    std::filesystem::remove(control);
    ASSERT_TRUE(WaitForHealth(*cli, 200, std::chrono::seconds(30)));
  }
  const json done = WaitForStudy(*cli, id);
  ASSERT_EQ(done["status"], "successful") << done.dump();
  ExpectSameAsCli(server, *cli, id,
                  "--algorithms SD --mpr 0.5,1 --iterations 5000 --seed 12",
                  dir);
}

// A real full disk: a small tmpfs holds the database; a filler file takes the
// rest of it.
TEST(StorageFaultTest, AFullDiskPausesWorkThenItResumesIdentical) {
  if (geteuid() != 0) {
    GTEST_SKIP() << "mounting a tmpfs needs root (CI runs as root); skipped";
  }
  TempDir dir;
  const std::string disk = dir.File("disk");
  std::filesystem::create_directory(disk);
  ASSERT_EQ(mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=16m"), 0)
      << "mount tmpfs: " << std::strerror(errno);
  struct Unmount {
    std::string path;
    ~Unmount() { umount2(path.c_str(), MNT_DETACH); }
  } unmount{disk};

  ServerProcess server(dir.path());
  server.set_db(disk + "/t.sqlite");
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  auto res = cli->Post("/api/v1/studies",
                       R"({"algorithms": ["SD", "DB"], "mpr": [0, 0.5, 1],
                           "iterations": 4000, "seed": 31})",
                       "application/json");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
  const int64_t id = json::parse(res->body)["id"];
  WaitForProgress(*cli, id);

  // Fill the disk.
  const std::string filler = disk + "/filler";
  {
    std::FILE* f = std::fopen(filler.c_str(), "wb");
    ASSERT_TRUE(f);
    std::vector<char> block(1 << 16, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() &&
           std::fflush(f) == 0) {
    }
    std::fclose(f);
  }
  auto health = WaitForHealth(*cli, 503, std::chrono::seconds(60));
  ASSERT_TRUE(health && health->status == 503) << server.Log();
  const json h = json::parse(health->body);
  EXPECT_EQ(h["status"], "degraded");
  EXPECT_EQ(h["reason"], "disk full") << health->body;
  EXPECT_EQ(health->get_header_value("Retry-After"), "2");
  ExpectPaused(*cli, id, "disk_full");

  // Free the space: the work goes on by itself.
  std::filesystem::remove(filler);
  const json done = WaitForStudy(*cli, id, std::chrono::seconds(120));
  ASSERT_EQ(done["status"], "successful") << done.dump() << server.Log();
  health = cli->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  ExpectSameAsCli(
      server, *cli, id,
      "--algorithms SD,DB --mpr 0,0.5,1 --iterations 4000 --seed 31", dir);
  EXPECT_EQ(server.Stop(), 0);
}

}  // namespace
}  // namespace platoonlab::testing
