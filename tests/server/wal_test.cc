// The WAL stays bounded while clients poll a running study (reads in short
// transactions, checkpoints by the writer), and is truncated once the writer
// is idle. The long form is bench/wal_bench.sh (a 10^6-iteration study).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

int64_t FileSize(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 ? st.st_size : 0;
}

TEST(WalTest, SixteenPollersKeepTheWalBoundedAndIdleTruncatesIt) {
  TempDir dir;
  // 16 clients from one address, each reconnecting for every request. A
  // connection counts against the per-address cap until its server thread has
  // closed it, which on a loaded 2-core machine can be after the client has
  // reconnected twice more: the cap (tested in front_door_test.cc) is lifted
  // to every thread here, since this test is about the WAL.
  ServerProcess server(dir.path(), {"--http-threads", "64",
                                    "--max-connections-per-address", "64"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  // 9,000 iterations in the release build (about 7 s under the pollers); a
  // fifth of that under TSan, where the 16 pollers' own work is 15x dearer.
  const int iterations = kThreadSanitizer ? 300 : 1500;
  auto res = cli->Post("/api/v1/studies",
                       R"({"algorithms": ["SD", "DB"], "mpr": [0, 0.5, 1],
                           "iterations": )" +
                           std::to_string(iterations) + R"(, "seed": 3})",
                       "application/json");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
  const std::string path =
      "/api/v1/studies/" + json::parse(res->body)["id"].dump();

  std::atomic<bool> done{false};
  std::atomic<int64_t> wal_max{0}, requests{0}, errors{0};
  const std::string wal = server.db() + "-wal";
  std::thread sampler([&] {
    while (!done) {
      const int64_t n = FileSize(wal);
      if (n > wal_max) wal_max = n;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  std::vector<std::thread> pollers;
  for (int c = 0; c < 16; ++c) {
    pollers.emplace_back([&, c] {
      auto client = server.Client();
      const std::string paths[] = {path, path + "/summary",
                                   path + "/iterations?limit=100",
                                   path + "/iterations?format=csv"};
      for (int i = c; !done; ++i) {
        auto r = client->Get(paths[i % 4].c_str());
        ++requests;
        if (!r || r->status != 200) {
          if (++errors <= 5) {
            std::fprintf(stderr, "%s: %s %s\n", paths[i % 4].c_str(),
                         r ? std::to_string(r->status).c_str()
                           : httplib::to_string(r.error()).c_str(),
                         r ? r->body.substr(0, 200).c_str() : "");
          }
        }
      }
    });
  }
  const json study =
      WaitForStudy(*cli, json::parse(res->body)["id"],
                   std::chrono::seconds(90) * (kThreadSanitizer ? 3 : 1));
  done = true;
  for (auto& t : pollers) t.join();
  sampler.join();
  ASSERT_EQ(study["status"], "successful");
  EXPECT_EQ(errors, 0);
  std::printf("WAL maximum %.2f MiB over %lld requests of 16 pollers\n",
              static_cast<double>(wal_max) / (1 << 20),
              static_cast<long long>(requests.load()));
  // journal_size_limit (64 MiB) bounds it; in practice the checkpoints keep it
  // near the 4 MiB autocheckpoint.
  EXPECT_LE(wal_max, int64_t{64} << 20);

  // Idle: the writer truncates the WAL.
  int64_t idle = FileSize(wal);
  for (int i = 0; i < 100 && idle > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    idle = FileSize(wal);
  }
  EXPECT_EQ(idle, 0) << "the WAL was not truncated once the writer was idle";
}

}  // namespace
}  // namespace platoonlab::testing
