// How the request threads share the machine with the workers: the CPU budget
// (http/cpu_budget.h) spaces requests while the workers simulate and never
// otherwise; the study texts are reused only for an equal row
// (api/study_body_cache.h); clients that connect per request are not refused
// by the per-address cap.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "api/study_body_cache.h"
#include "http/cpu_budget.h"
#include "server_process.h"
#include "study/clock.h"

namespace platoonlab::testing {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// Spends `seconds` of this thread's CPU time.
void Burn(double seconds) {
  const auto until = study::ThreadCpuTime() +
                     std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::duration<double>(seconds));
  volatile double x = 0;
  while (study::ThreadCpuTime() < until) {
    for (int i = 0; i < 1000; ++i) x = x + 1.0;
  }
}

TEST(CpuBudgetTest, SpacesRequestsToItsShareWhileContended) {
  // 10 requests of 4 ms of CPU at 0.1 cores with a 5 ms burst: from the first
  // start to the last, at least 9 * 40 ms - 5 ms must pass, however fast the
  // machine (a slower one only takes longer).
  http::CpuBudget budget(
      0.1, milliseconds(5), [] { return true; }, nullptr);
  const auto t0 = Clock::now();
  Clock::time_point last_start;
  for (int i = 0; i < 10; ++i) {
    const http::CpuBudget::Ticket t = budget.Admit();
    last_start = Clock::now();
    EXPECT_TRUE(t.charged);
    Burn(0.004);
    budget.Settle(t);
  }
  const double spread = std::chrono::duration<double>(last_start - t0).count();
  EXPECT_GE(spread, 0.9 * (9 * 0.040 - 0.005)) << spread;
  EXPECT_GE(budget.waited(), 8);
  EXPECT_GT(budget.waited_seconds(), 0.2);
}

TEST(CpuBudgetTest, NeverWaitsUncontendedOrUnbounded) {
  std::atomic<bool> contended{false};
  http::CpuBudget idle(
      0.01, milliseconds(1), [&] { return contended.load(); }, nullptr);
  http::CpuBudget unbounded(
      0.0, milliseconds(1), [] { return true; }, nullptr);
  for (int i = 0; i < 20; ++i) {
    for (http::CpuBudget* b : {&idle, &unbounded}) {
      const http::CpuBudget::Ticket t = b->Admit();
      EXPECT_FALSE(t.charged);
      Burn(0.002);
      b->Settle(t);
    }
  }
  EXPECT_EQ(idle.waited(), 0);
  EXPECT_EQ(unbounded.waited(), 0);
  // Contended again: the debt starts from now, not from the idle requests.
  contended = true;
  const http::CpuBudget::Ticket t = idle.Admit();
  EXPECT_TRUE(t.charged);
  idle.Settle(t);
  EXPECT_EQ(idle.waited(), 0);
}

TEST(CpuBudgetTest, StopEndsAWait) {
  // 50 ms of CPU at 0.01 cores: the next request's turn is ~5 s away.
  http::CpuBudget budget(
      0.01, milliseconds(1), [] { return true; }, nullptr);
  const http::CpuBudget::Ticket first = budget.Admit();
  Burn(0.05);
  budget.Settle(first);
  std::thread stopper([&] {
    std::this_thread::sleep_for(milliseconds(100));
    budget.Stop();
  });
  const auto t0 = Clock::now();
  budget.Settle(budget.Admit());
  const double waited =
      std::chrono::duration<double>(Clock::now() - t0).count();
  stopper.join();
  EXPECT_LT(waited, 3.0);
  EXPECT_EQ(budget.waited(), 1);
  // Stopped: no more waits.
  budget.Settle(budget.Admit());
  EXPECT_EQ(budget.waited(), 1);
}

TEST(CpuBudgetTest, AHeavyRequestLeavesAtMostTheLongestWait) {
  // 50 ms of CPU at 0.01 cores is 5 s of debt; the next request waits
  // kMaxWait (0.5 s), not 5 s.
  http::CpuBudget budget(
      0.01, milliseconds(1), [] { return true; }, nullptr);
  const http::CpuBudget::Ticket heavy = budget.Admit();
  Burn(0.05);
  budget.Settle(heavy);
  const auto t0 = Clock::now();
  budget.Settle(budget.Admit());
  const double waited =
      std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(waited, 0.8 * 0.5);
  EXPECT_LT(waited, 2.0);
  EXPECT_EQ(budget.waited(), 1);
}

TEST(StudyBodyCacheTest, ReusesATextOnlyForAnEqualRow) {
  api::StudyBodyCache cache(2);
  int builds = 0;
  auto text = [&](const study::StudyRow& r) {
    return cache.Get(r, [&] {
      ++builds;
      return "study " + std::to_string(r.id) + " at " +
             std::to_string(r.iterations_done);
    });
  };
  study::StudyRow a;
  a.id = 1;
  a.config_json = R"({"hv": 1})";
  EXPECT_EQ(text(a), "study 1 at 0");
  EXPECT_EQ(text(a), "study 1 at 0");
  EXPECT_EQ(builds, 1);
  a.iterations_done = 64;  // a chunk committed
  EXPECT_EQ(text(a), "study 1 at 64");
  EXPECT_EQ(builds, 2);
  a.finished_at = "2026-12-25T12:00:00Z";
  text(a);
  EXPECT_EQ(builds, 3);
  // Two entries: a third study evicts the least recently used.
  study::StudyRow b = a, c = a;
  b.id = 2;
  c.id = 3;
  text(b);
  text(a);  // a is used after b
  text(c);  // evicts b
  EXPECT_EQ(builds, 5);
  text(a);
  EXPECT_EQ(builds, 5);
  text(b);
  EXPECT_EQ(builds, 6);
}

// 16 clients, each making a new connection per request (httplib's client
// without keep-alive, as curl in a loop), poll a study while both workers
// simulate it: the per-address cap (24) counts a closing connection's slot
// free once its answer is decided, so none is refused although each client
// reconnects while its last answer is still being written (before, the same
// load got hundreds of 503s a second).
TEST(ConnectionSlotTest, ClientsThatConnectPerRequestAreNotRefused) {
  TempDir dir;
  // Unbounded request threads: the most connections per second.
  ServerProcess server(dir.path(), {"--request-cpu", "0"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto admin = server.Client();
  auto created = admin->Post("/api/v1/studies",
                             R"({"algorithms": ["SD", "DB"], "mpr": [0.5, 1],
                                 "iterations": 100000, "seed": 5})",
                             "application/json");
  ASSERT_TRUE(created && created->status == 201)
      << (created ? created->body : "");
  const int64_t id = json::parse(created->body)["id"];
  const std::string path = "/api/v1/studies/" + std::to_string(id);
  std::atomic<int> refused{0}, failed{0}, ok{0}, sent{0};
  const auto end = Clock::now() + std::chrono::seconds(4);
  std::vector<std::thread> clients;
  for (int c = 0; c < 16; ++c) {
    clients.emplace_back([&, c] {
      for (int i = 0; Clock::now() < end; ++i) {
        ++sent;
        httplib::Client cli("127.0.0.1", server.port());
        cli.set_keep_alive(false);
        cli.set_read_timeout(30, 0);
        auto res = cli.Get(((i + c) % 2 ? path : path + "/summary").c_str());
        if (!res) {
          ++failed;
        } else if (res->status == 503) {
          ++refused;
        } else if (res->status == 200) {
          ++ok;
        }
      }
    });
  }
  for (auto& t : clients) t.join();
  const json status = json::parse(admin->Get(path.c_str())->body);
  EXPECT_EQ(refused.load(), 0);
  EXPECT_EQ(failed.load(), 0);
  EXPECT_EQ(ok.load(), sent.load());
  std::printf("[ per-request connections ] %d requests in 4 s\n", sent.load());
  EXPECT_EQ(server.Log().find("over the per-address limit"), std::string::npos);
  EXPECT_NE(status["status"], "failed") << status.dump();
}

}  // namespace
}  // namespace platoonlab::testing
