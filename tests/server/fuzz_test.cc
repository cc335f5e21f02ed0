// A property of POST /api/v1/studies under random documents: for a bounded
// time, random JSON (random nesting up to 3x the depth limit, every type,
// sizes up to the body limit) and mutations of a valid study are posted; the
// process lives, and every answer is a 2xx or 4xx that openapi.json lists for
// the operation and whose body validates against its schema.
#include <gtest/gtest.h>

#include <random>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

using Clock = std::chrono::steady_clock;

// [s] how long the property is exercised (a fixed seed: a failure repeats).
constexpr double kSeconds = 8.0;
constexpr size_t kBodyLimit = 1 << 20;

class Generator {
 public:
  explicit Generator(uint64_t seed) : rng_(seed) {}

  int Int(int lo, int hi) {
    return std::uniform_int_distribution<int>(lo, hi)(rng_);
  }
  bool Chance(double p) { return std::bernoulli_distribution(p)(rng_); }

  // A random value; containers at most `depth` deep.
  json Value(int depth) {
    const int kind = Int(0, depth > 0 ? 8 : 5);
    switch (kind) {
      case 0:
        return nullptr;
      case 1:
        return Chance(0.5);
      case 2: {
        static const int64_t edges[] = {0,  1,         -1,        63,
                                        64, INT64_MAX, INT64_MIN, 10000001};
        return Chance(0.5) ? json(edges[Int(0, 7)]) : json(Int(-1000, 1000));
      }
      case 3: {
        static const double edges[] = {0.0,    1.0,    0.5,   -0.0,   1e308,
                                       -1e308, 1e-300, 0.001, 0.0005, 3600.0};
        return Chance(0.5) ? json(edges[Int(0, 9)])
                           : json(std::uniform_real_distribution<double>(
                                 -10, 10)(rng_));
      }
      case 4:
      case 5:
        return String();
      case 6:
      case 7: {
        json a = json::array();
        const int n = Int(0, Chance(0.1) ? 200 : 4);
        for (int i = 0; i < n; ++i) a.push_back(Value(depth - 1));
        return a;
      }
      default: {
        json o = json::object();
        const int n = Int(0, 5);
        for (int i = 0; i < n; ++i) o[Key()] = Value(depth - 1);
        return o;
      }
    }
  }

  std::string String() {
    static const char* words[] = {"SD",       "DB",      "SMC",      "TKED",
                                  "",         "sd",      "0:1:0.1",  "0,0.5",
                                  "lbfgs",    "delayed", "\xff\xfe", "\\u0000",
                                  "time.dt_s"};
    if (Chance(0.6)) return words[Int(0, 12)];
    const size_t n = Chance(0.05) ? Int(1000, 600000) : Int(0, 30);
    std::string s;
    for (size_t i = 0; i < n; ++i) s += static_cast<char>(Int(32, 126));
    return s;
  }

  std::string Key() {
    static const char* keys[] = {
        "name",           "algorithms",   "mpr",
        "iterations",     "seed",         "params",
        "from",           "to",           "step",
        "time.dt_s",      "time.t_max_s", "platoon.n_vehicles",
        "tked.horizon_s", "tked.blocks",  "stats.energy_bin_kj",
        "hv.reaction"};
    return Chance(0.8) ? keys[Int(0, 15)] : String();
  }

  // A valid study with up to three of its parts replaced by random values.
  json MutatedStudy() {
    json s = {{"algorithms", {"SD"}},
              {"mpr", {0.5}},
              {"iterations", 2},
              {"params", {{"time.t_max_s", 1}}}};
    const int n = Int(0, 3);
    for (int i = 0; i < n; ++i) {
      const std::string key = Key();
      // (an earlier mutation may have replaced "params" by a non-object)
      if (Chance(0.5) && key.find('.') != std::string::npos &&
          s["params"].is_object()) {
        s["params"][key] = Value(2);
      } else {
        s[key] = Value(3);
      }
    }
    return s;
  }

  // Raw text nested `depth` deep (built as text: no recursion here either).
  std::string Deep(int depth) {
    std::string open, close;
    for (int i = 0; i < depth; ++i) {
      const bool array = Chance(0.5);
      open += array ? "[" : "{\"k\":";
      close += array ? ']' : '}';
    }
    return open + "0" + std::string(close.rbegin(), close.rend());
  }

  std::string Document() {
    switch (Int(0, 5)) {
      case 0:
        return Deep(Int(1, 192));
      case 1:
        return Text(MutatedStudy());
      case 2:
        // Truncated or spliced text.
        {
          std::string t = Text(MutatedStudy());
          return t.substr(0, Int(0, static_cast<int>(t.size())));
        }
      case 3:
        return Text(Value(Int(0, 6)));
      default: {
        json o = json::object();
        const int n = Int(0, 8);
        for (int i = 0; i < n; ++i) o[Key()] = Value(Int(0, 5));
        return Text(o);
      }
    }
  }

 private:
  // Invalid UTF-8 in strings is sent as U+FFFD.
  static std::string Text(const json& j) {
    return j.dump(-1, ' ', false, json::error_handler_t::replace);
  }
  std::mt19937_64 rng_;
};

TEST(FuzzTest, RandomDocumentsGetDocumented2xxOr4xxAndTheServerLives) {
  TempDir dir;
  // Small limits: what a random document gets accepted for stays short.
  ServerProcess server(
      dir.path(), {"--max-study-cost", "2e7", "--max-active-studies", "3"});
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  cli->set_read_timeout(30, 0);
  const json openapi = json::parse(cli->Get("/api/v1/openapi.json")->body);
  const json& responses =
      openapi["paths"]["/api/v1/studies"]["post"]["responses"];
  Generator gen(20261216);
  std::map<int, int> by_status;
  int posted = 0;
  const auto end = Clock::now() + std::chrono::duration<double>(kSeconds);
  while (Clock::now() < end) {
    std::string body = gen.Document();
    if (body.size() > kBodyLimit) body.resize(kBodyLimit);
    auto res = cli->Post("/api/v1/studies", body, "application/json");
    ASSERT_TRUE(res) << "no answer to a " << body.size()
                     << "-byte document: " << body.substr(0, 200);
    ++posted;
    ++by_status[res->status];
    const int st = res->status;
    ASSERT_TRUE((st >= 200 && st < 300) || (st >= 400 && st < 500))
        << st << " for " << body.substr(0, 200) << ": " << res->body;
    ASSERT_TRUE(responses.contains(std::to_string(st)))
        << st << " is not documented for POST /api/v1/studies";
    const json answer = json::parse(res->body, nullptr, false);
    ASSERT_FALSE(answer.is_discarded()) << res->body.substr(0, 200);
    const auto errors = ValidateSchema(
        openapi, SchemaRef(st < 300 ? "Study" : "Problem"), answer);
    ASSERT_TRUE(errors.empty())
        << errors[0] << " in " << res->body.substr(0, 300) << " for "
        << body.substr(0, 200);
    if (st >= 400) {
      EXPECT_EQ(res->get_header_value("Content-Type"),
                "application/problem+json");
      EXPECT_LT(res->body.size(), 16000u) << body.substr(0, 200);
    }
  }
  std::printf("fuzz: %d documents in %.0f s;", posted, kSeconds);
  for (const auto& [st, n] : by_status) std::printf(" %d: %d", st, n);
  std::printf("\n");
  EXPECT_GT(posted, 100);
  EXPECT_GE(by_status.size(), 2u);  // refusals and acceptances both seen
  EXPECT_TRUE(server.running());
  EXPECT_EQ(cli->Get("/healthz")->status, 200);
}

}  // namespace
}  // namespace platoonlab::testing
