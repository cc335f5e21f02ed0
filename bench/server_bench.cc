// platoonlab_bench: latency of the study server under polling while a study
// keeps every worker busy. N clients (keep-alive connections; with
// --new-connections, a connection per request) alternate
// GET /api/v1/studies/{id} and GET /api/v1/studies/{id}/summary for a while;
// prints p50/p99/max latency, errors, and the study's iterations/s meanwhile.
//   platoonlab_bench --port PORT [--clients 16] [--seconds 10] [--token T]
//                    [--study JSON] [--conditional] [--interval-ms MS]
//                    [--wal FILE] [--new-connections]
// With --wal, also samples the size of FILE (the database's -wal) every 5 ms
// while the clients poll and prints its maximum.
#include <httplib.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

struct Options {
  int port = 0;
  int clients = 16;
  double seconds = 10;
  std::string token;
  bool conditional = false;  // send If-None-Match as the dashboard does
  int interval_ms = 0;  // pause of each client between two requests (0: none)
  std::string wal;      // file whose size is sampled (empty: none)
  bool new_connections = false;  // a connection per request (curl in a loop)
  std::string study =
      R"({"name":"bench","algorithms":["SD","DB","SMC"],"mpr":{"from":0,"to":1,"step":0.1},)"
      R"("iterations":30000,"seed":1})";
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i =
      std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

int64_t Done(httplib::Client& cli, const std::string& path) {
  auto r = cli.Get(path.c_str());
  return r && r->status == 200
             ? json::parse(r->body)["iterations_done"].get<int64_t>()
             : -1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] {
      return i + 1 < argc ? std::string(argv[++i]) : std::string();
    };
    if (a == "--port")
      o.port = std::atoi(next().c_str());
    else if (a == "--clients")
      o.clients = std::atoi(next().c_str());
    else if (a == "--seconds")
      o.seconds = std::atof(next().c_str());
    else if (a == "--token")
      o.token = next();
    else if (a == "--study")
      o.study = next();
    else if (a == "--conditional")
      o.conditional = true;
    else if (a == "--new-connections")
      o.new_connections = true;
    else if (a == "--wal")
      o.wal = next();
    else if (a == "--interval-ms")
      o.interval_ms = std::atoi(next().c_str());
    else {
      std::fprintf(stderr, "platoonlab_bench: unknown option '%s'\n",
                   a.c_str());
      return 2;
    }
  }
  if (o.port <= 0 || o.clients < 1 || o.seconds <= 0) {
    std::fprintf(stderr, "platoonlab_bench: --port PORT is required\n");
    return 2;
  }
  auto client = [&] {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", o.port);
    c->set_read_timeout(30, 0);
    c->set_keep_alive(!o.new_connections);
    if (!o.token.empty()) c->set_bearer_token_auth(o.token);
    return c;
  };
  auto admin = client();
  auto created = admin->Post("/api/v1/studies", o.study, "application/json");
  if (!created || created->status != 201) {
    std::fprintf(stderr, "platoonlab_bench: cannot create the study: %s\n",
                 created ? created->body.c_str() : "no answer");
    return 1;
  }
  const json study = json::parse(created->body);
  const std::string path = "/api/v1/studies/" + study["id"].dump();
  // Let every worker get going.
  while (Done(*admin, path) <= 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));

  const int64_t done0 = Done(*admin, path);
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(o.seconds));
  std::vector<std::vector<double>> latencies(o.clients);
  std::atomic<int64_t> errors{0}, not_modified{0};
  std::vector<std::thread> threads;
  for (int c = 0; c < o.clients; ++c) {
    threads.emplace_back([&, c] {
      auto cli = client();
      std::string etags[2];
      for (int i = 0; Clock::now() < end; ++i) {
        const int which = i % 2;
        const std::string p = which ? path + "/summary" : path;
        httplib::Headers h;
        if (o.conditional && !etags[which].empty())
          h.emplace("If-None-Match", etags[which]);
        const auto s = Clock::now();
        auto r = cli->Get(p.c_str(), h);
        latencies[c].push_back(
            std::chrono::duration<double, std::milli>(Clock::now() - s)
                .count());
        if (!r || (r->status != 200 && r->status != 304)) {
          ++errors;
        } else {
          if (r->status == 304) ++not_modified;
          etags[which] = r->get_header_value("ETag");
        }
        if (o.interval_ms > 0)
          std::this_thread::sleep_for(std::chrono::milliseconds(o.interval_ms));
      }
    });
  }
  std::atomic<int64_t> wal_max{0};
  std::thread sampler([&] {
    if (o.wal.empty()) return;
    while (Clock::now() < end) {
      struct stat st {};
      if (stat(o.wal.c_str(), &st) == 0 && st.st_size > wal_max.load())
        wal_max = st.st_size;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  for (auto& t : threads) t.join();
  sampler.join();
  const double elapsed =
      std::chrono::duration<double>(Clock::now() - t0).count();
  const int64_t done1 = Done(*admin, path);
  json status = json::parse(admin->Get(path.c_str())->body);
  admin->Delete(path.c_str());

  std::vector<double> all;
  for (auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
  std::printf(
      "clients            %d (%s GETs of the study and its summary, "
      "alternating, "
      "%d ms apart, %s)\n",
      o.clients, o.conditional ? "conditional" : "plain", o.interval_ms,
      o.new_connections ? "a connection per request" : "kept alive");
  std::printf("duration           %.1f s\n", elapsed);
  std::printf("requests           %zu (%.0f/s), %lld answered 304\n",
              all.size(), all.size() / elapsed,
              static_cast<long long>(not_modified.load()));
  std::printf("errors             %lld\n",
              static_cast<long long>(errors.load()));
  std::printf("latency p50        %.2f ms\n", Percentile(all, 0.50));
  std::printf("latency p99        %.2f ms\n", Percentile(all, 0.99));
  std::printf("latency p99.9      %.2f ms\n", Percentile(all, 0.999));
  std::printf("latency max        %.2f ms\n", Percentile(all, 1.0));
  std::printf(
      "study              %s, %lld/%lld iterations when measured\n",
      status["status"].get<std::string>().c_str(),
      static_cast<long long>(done1),
      static_cast<long long>(status["iterations_total"].get<int64_t>()));
  std::printf("study throughput   %.0f iterations/s while polled\n",
              (done1 - done0) / elapsed);
  if (!o.wal.empty()) {
    std::printf("WAL maximum        %.2f MiB (%s)\n",
                static_cast<double>(wal_max.load()) / (1 << 20), o.wal.c_str());
  }
  return errors.load() == 0 ? 0 : 1;
}
