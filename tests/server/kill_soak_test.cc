// Kill soak: a mixed workload (three owners submitting with Idempotency-Keys,
// cancelling, pollers reading every resource) against a real server that is
// killed with SIGKILL at random moments (seeded; the seed and every moment are
// printed) and restarted each time. At the end every study that was not
// cancelled has finished with records and a summary equal to the CLI's
// (`platoonlab run --db` and its --json), each submission made exactly one
// study, and a cancel that was answered 200 stayed cancelled.
//
// Sizing against the crash-loop guard (a study fails after 3 unclean deaths
// at the same chunk): a kill counts only against the chunks running at that
// moment (at most --workers = 2). A chunk here is 64 SD/DB/SMC iterations:
// at most ~30 ms on a loaded 2-core machine (SD, the slowest, runs 2,300
// iterations/s there). A chunk a kill interrupted is uncommitted, so after
// the restart it is at the front of its study's queue; with at most 6 active
// studies (two per owner) taking turns on 2 workers it is handed out within
// 3 chunk times and committed within ~4 x 30 ms = 120 ms of the restart,
// while the next kill comes no sooner than kMinUptime = 700 ms after it. So no
// chunk is running at two kills, let alone three: every chunk takes at most
// one hit, whatever the number of kills (the long form too).
//
// PLATOONLAB_SOAK_SEED picks the moments (default: from the clock, printed);
// PLATOONLAB_SOAK_KILLS and PLATOONLAB_SOAK_SCALE (study sizes) make the long
// form (tests/server/kill_soak.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
constexpr const char* kJson = "application/json";
constexpr milliseconds kMinUptime{700};
constexpr milliseconds kMaxUptime{1800};

int64_t EnvInt(const char* name, int64_t fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoll(v) : fallback;
}

std::string CreateToken(const std::string& db, const std::string& user) {
  std::string out;
  EXPECT_EQ(RunCli("token create --db " + db + " --user " + user, &out), 0)
      << out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out.substr(out.rfind('\n') + 1);
}

struct Planned {
  std::string owner;
  json body;
  std::string key;      // Idempotency-Key
  bool cancel = false;  // the canceller asks to cancel it
  // Filled in by the workload.
  int64_t id = 0;
  bool cancel_ok = false;  // DELETE answered 200
};

// The server's port changes at every restart; clients are made per request.
class Soak {
 public:
  std::unique_ptr<httplib::Client> Client(const std::string& token) {
    auto cli = std::make_unique<httplib::Client>("127.0.0.1", port_.load());
    cli->set_connection_timeout(1, 0);
    cli->set_read_timeout(5, 0);
    cli->set_bearer_token_auth(token);
    return cli;
  }
  void SetPort(int port) { port_ = port; }
  std::atomic<bool> stop{false};

  // An answer the workload never expects (a 500, a 4xx that is not the
  // client's fault); a kill only ever shows as a failed connection or a 503.
  void Unexpected(const std::string& what) {
    std::lock_guard<std::mutex> lock(mu_);
    if (unexpected_.size() < 20) unexpected_.push_back(what);
  }
  std::vector<std::string> unexpected() {
    std::lock_guard<std::mutex> lock(mu_);
    return unexpected_;
  }

 private:
  std::atomic<int> port_{0};
  std::mutex mu_;
  std::vector<std::string> unexpected_;
};

// POSTs until the server answers 201 (or 200: the same key seen before the
// kill); a refused connection or a 503 is retried, as a client would.
int64_t Submit(Soak* soak, const std::string& token, const Planned& p) {
  const httplib::Headers key = {{"Idempotency-Key", p.key}};
  for (int attempt = 0; attempt < 2000 && !soak->stop; ++attempt) {
    auto res =
        soak->Client(token)->Post("/api/v1/studies", key, p.body.dump(), kJson);
    if (res && (res->status == 201 || res->status == 200)) {
      return json::parse(res->body)["id"].get<int64_t>();
    }
    if (res && res->status != 503 && res->status != 429) {
      soak->Unexpected("POST " + p.key + ": " + std::to_string(res->status) +
                       " " + res->body);
      return 0;
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
  return 0;
}

TEST(KillSoakTest, TenKillsLoseNothingAndDuplicateNothing) {
  const uint64_t seed = static_cast<uint64_t>(EnvInt(
      "PLATOONLAB_SOAK_SEED",
      std::chrono::system_clock::now().time_since_epoch().count() % 1000000));
  const int kills = static_cast<int>(EnvInt("PLATOONLAB_SOAK_KILLS", 10));
  const int scale = static_cast<int>(EnvInt("PLATOONLAB_SOAK_SCALE", 1));
  std::printf("kill soak: PLATOONLAB_SOAK_SEED=%llu, %d kills, scale %d\n",
              static_cast<unsigned long long>(seed), kills, scale);
  std::mt19937_64 rng(seed);

  TempDir dir;
  ServerProcess server(dir.path(), {"--auth", "on", "--workers", "2"});
  const std::vector<std::string> owners = {"alice", "bob", "carol"};
  std::map<std::string, std::string> tokens;
  for (const auto& o : owners) tokens[o] = CreateToken(server.db(), o);

  // Each owner submits its studies one after another while the kills go on,
  // keeping two active at a time, so there is always work to interrupt
  // whatever the machine's speed: many 64-iteration chunks each, and every
  // fourth is cancelled once it has started.
  constexpr int kPerOwner = 60;  // more than the kills leave time for
  std::vector<Planned> plan;
  const std::vector<std::vector<std::string>> algorithm_sets = {
      {"SD"}, {"DB", "SMC"}, {"SMC"}, {"SD", "DB"}, {"DB"}};
  for (size_t o = 0; o < owners.size(); ++o) {
    for (int i = 0; i < kPerOwner; ++i) {
      Planned p;
      p.owner = owners[o];
      p.key = owners[o] + "-" + std::to_string(i);
      const int chunks = std::uniform_int_distribution<int>(6, 14)(rng) * scale;
      p.body = {{"name", "soak " + p.key},
                {"algorithms", algorithm_sets[(o + i) % algorithm_sets.size()]},
                {"mpr", i % 2 ? json{0.25, 0.75} : json{0.5}},
                {"iterations", 64 * chunks},
                {"seed", 1000 + 100 * o + i}};
      p.cancel = i % 4 == 3;
      plan.push_back(std::move(p));
    }
  }

  ASSERT_TRUE(server.Start()) << server.Log();
  Soak soak;
  soak.SetPort(server.port());

  std::vector<std::thread> threads;
  std::atomic<bool> kills_done{false};
  std::mutex plan_mu;  // guards Planned::id and ::cancel_ok
  auto finished = [&](const Planned& p) {
    auto res = soak.Client(tokens[p.owner])
                   ->Get(("/api/v1/studies/" + std::to_string(p.id)).c_str());
    if (!res || res->status != 200) return false;
    const std::string status = json::parse(res->body)["status"];
    return status == "successful" || status == "failed" ||
           status == "dismissed";
  };
  for (const auto& owner : owners) {
    threads.emplace_back([&, owner] {
      std::vector<Planned*> active;
      for (Planned& p : plan) {
        if (p.owner != owner) continue;
        while (active.size() >= 2 && !kills_done) {
          std::erase_if(active, [&](Planned* q) { return finished(*q); });
          std::this_thread::sleep_for(milliseconds(50));
        }
        if (kills_done) break;
        const int64_t id = Submit(&soak, tokens[owner], p);
        std::lock_guard<std::mutex> lock(plan_mu);
        p.id = id;
        active.push_back(&p);
      }
    });
  }
  // The canceller: once a study to cancel has started, cancels it.
  threads.emplace_back([&] {
    std::set<size_t> pending;
    for (size_t i = 0; i < plan.size(); ++i) {
      if (plan[i].cancel) pending.insert(i);
    }
    while (!pending.empty() && !kills_done) {
      for (auto it = pending.begin(); it != pending.end();) {
        int64_t id;
        {
          std::lock_guard<std::mutex> lock(plan_mu);
          id = plan[*it].id;
        }
        const std::string& token = tokens[plan[*it].owner];
        const std::string path = "/api/v1/studies/" + std::to_string(id);
        if (id == 0) {
          ++it;
          continue;
        }
        auto st = soak.Client(token)->Get(path.c_str());
        if (!st || st->status != 200 ||
            json::parse(st->body)["iterations_done"].get<int64_t>() == 0) {
          ++it;
          continue;
        }
        auto res = soak.Client(token)->Delete(path.c_str());
        if (res && res->status == 200) {
          std::lock_guard<std::mutex> lock(plan_mu);
          plan[*it].cancel_ok = true;
        }
        // 409: finished before the cancel (or cancelled by a DELETE whose
        // answer a kill lost): the final status tells which.
        if (res && res->status != 200 && res->status != 409 &&
            res->status != 503) {
          soak.Unexpected("DELETE " + path + ": " +
                          std::to_string(res->status));
        }
        it = res && res->status != 503 ? pending.erase(it) : std::next(it);
      }
      std::this_thread::sleep_for(milliseconds(100));
    }
  });
  // Pollers: what the dashboard reads, with a cursor through the records.
  for (int k = 0; k < 3; ++k) {
    threads.emplace_back([&, k] {
      const std::string& token = tokens[owners[k]];
      std::mt19937 local(static_cast<unsigned>(seed) + k);
      while (!soak.stop) {
        int64_t id;
        {
          std::lock_guard<std::mutex> lock(plan_mu);
          id = plan[local() % plan.size()].id;
        }
        const std::string base = "/api/v1/studies/" + std::to_string(id);
        for (const std::string& path :
             {std::string("/api/v1/studies?limit=100"), base, base + "/summary",
              base + "/iterations?limit=50", base + "/crashes?limit=50"}) {
          if (id == 0 && path != "/api/v1/studies?limit=100") continue;
          auto res = soak.Client(token)->Get(path.c_str());
          if (res && res->status != 200 && res->status != 503) {
            soak.Unexpected("GET " + path + ": " + std::to_string(res->status) +
                            " " + res->body);
          }
        }
        std::this_thread::sleep_for(milliseconds(20));
      }
    });
  }

  // However the test ends, the workload's threads stop and are joined.
  struct Joiner {
    std::vector<std::thread>* threads;
    Soak* soak;
    std::atomic<bool>* kills_done;
    ~Joiner() {
      *kills_done = true;
      soak->stop = true;
      for (auto& t : *threads) {
        if (t.joinable()) t.join();
      }
    }
  } joiner{&threads, &soak, &kills_done};

  const auto t0 = Clock::now();
  for (int k = 0; k < kills; ++k) {
    const int wait = std::uniform_int_distribution<int>(
        static_cast<int>(kMinUptime.count()),
        static_cast<int>(kMaxUptime.count()))(rng);
    std::this_thread::sleep_for(milliseconds(wait));
    const auto at = std::chrono::duration_cast<milliseconds>(Clock::now() - t0);
    server.Kill9();
    int submitted = 0;
    {
      std::lock_guard<std::mutex> lock(plan_mu);
      for (const Planned& p : plan) submitted += p.id != 0;
    }
    std::printf("kill %d at +%lld ms (%d ms after ready), %d studies so far\n",
                k + 1, static_cast<long long>(at.count()), wait, submitted);
    std::fflush(stdout);
    ASSERT_TRUE(server.Start()) << server.Log();
    soak.SetPort(server.port());
  }
  kills_done = true;
  // The submitters and the canceller end; then every study is waited for.
  for (size_t i = 0; i < owners.size() + 1; ++i) threads[i].join();
  std::vector<const Planned*> studies;
  for (const Planned& p : plan) {
    if (p.id != 0) studies.push_back(&p);
  }
  const auto deadline = Clock::now() + std::chrono::seconds(120) * scale;
  bool all_done = false;
  while (!all_done && Clock::now() < deadline) {
    std::this_thread::sleep_for(milliseconds(200));
    all_done = std::all_of(studies.begin(), studies.end(),
                           [&](const Planned* p) { return finished(*p); });
  }
  soak.stop = true;
  for (auto& t : threads) {
    if (t.joinable()) t.join();
  }
  ASSERT_TRUE(all_done) << "not every study finished\n" << server.Log();
  for (const std::string& u : soak.unexpected()) ADD_FAILURE() << u;

  // One study per submission: the list (page by page) holds exactly the
  // submitted ones.
  auto admin_view = soak.Client(tokens["alice"]);
  std::set<int64_t> listed;
  size_t listed_count = 0;
  for (std::string next = "/api/v1/studies?limit=100"; !next.empty();) {
    auto list = admin_view->Get(next.c_str());
    ASSERT_TRUE(list && list->status == 200);
    const json page = json::parse(list->body);
    for (const json& st : page["studies"]) {
      listed.insert(st["id"].get<int64_t>());
      ++listed_count;
    }
    next = page["next"].is_string() ? page["next"].get<std::string>() : "";
  }
  std::set<int64_t> ids;
  for (const Planned* p : studies) ids.insert(p->id);
  EXPECT_EQ(ids.size(), studies.size()) << "two submissions, one study";
  EXPECT_EQ(listed_count, studies.size()) << "a submission made two studies";
  EXPECT_EQ(listed, ids);

  // The CLI runs every study that was not cancelled, uninterrupted, into
  // its own database; a plain server over it lists the same records.
  TempDir cli_dir;
  ServerProcess reference(cli_dir.path(), {"--auth", "off"});
  int cli_id = 0;
  std::vector<std::pair<const Planned*, int>> compared;
  int cancelled = 0;
  for (const Planned* planned : studies) {
    const Planned& p = *planned;
    auto res =
        admin_view->Get(("/api/v1/studies/" + std::to_string(p.id)).c_str());
    ASSERT_TRUE(res && res->status == 200);
    const json st = json::parse(res->body);
    if (p.cancel_ok) {
      EXPECT_EQ(st["status"], "dismissed")
          << p.key << ": a cancel answered 200 did not last";
    }
    if (st["status"] == "dismissed") {
      EXPECT_TRUE(p.cancel) << p.key << " was dismissed without a cancel";
      ++cancelled;
      continue;
    }
    EXPECT_EQ(st["status"], "successful") << p.key << ": " << st.dump();
    EXPECT_EQ(st["iterations_done"], st["iterations_total"]) << p.key;
    std::string algorithms, mprs;
    for (const auto& a : p.body["algorithms"]) {
      if (!algorithms.empty()) algorithms += ',';
      algorithms += a.get<std::string>();
    }
    for (const auto& m : p.body["mpr"]) {
      if (!mprs.empty()) mprs += ',';
      mprs += m.dump();
    }
    const std::string summary_file = cli_dir.File(p.key + ".json");
    std::string out;
    ASSERT_EQ(
        RunCli("run --algorithms " + algorithms + " --mpr " + mprs +
                   " --iterations " + p.body["iterations"].dump() + " --seed " +
                   p.body["seed"].dump() + " --threads 2 --db " +
                   reference.db() + " --json " + summary_file,
               &out),
        0)
        << out;
    auto summary = admin_view->Get(
        ("/api/v1/studies/" + std::to_string(p.id) + "/summary").c_str());
    ASSERT_TRUE(summary && summary->status == 200);
    EXPECT_EQ(summary->body, ReadFile(summary_file)) << p.key;
    compared.emplace_back(&p, ++cli_id);
  }
  std::printf("kill soak: %zu studies equal to the CLI's, %d cancelled\n",
              compared.size(), cancelled);
  ASSERT_TRUE(reference.Start()) << reference.Log();
  auto ref = reference.Client();
  for (const auto& [p, rid] : compared) {
    for (const char* list_name : {"iterations", "crashes"}) {
      const std::string q = std::string("/") + list_name + "?format=csv";
      auto mine = admin_view->Get(
          ("/api/v1/studies/" + std::to_string(p->id) + q).c_str());
      auto theirs =
          ref->Get(("/api/v1/studies/" + std::to_string(rid) + q).c_str());
      ASSERT_TRUE(mine && theirs && mine->status == 200 &&
                  theirs->status == 200);
      EXPECT_EQ(mine->body, theirs->body) << p->key << " " << list_name;
      if (std::string(list_name) == "iterations") {
        const size_t lines = static_cast<size_t>(
            std::count(mine->body.begin(), mine->body.end(), '\n'));
        EXPECT_EQ(lines, 1 + p->body["iterations"].get<size_t>() *
                                 p->body["algorithms"].size() *
                                 p->body["mpr"].size())
            << p->key;
      }
    }
  }
}

}  // namespace
}  // namespace platoonlab::testing
