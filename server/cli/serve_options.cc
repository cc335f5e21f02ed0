// platoonlab serve's options: parsing, defaults, validation, help.
#include "cli/serve_options.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <thread>
#include <vector>

#include "api/summary_cache.h"
#include "cli/args.h"
#include "http/peers.h"

namespace platoonlab::cli {
namespace {

bool ParseListen(const std::string& text, std::string* host, int* port) {
  std::string h, p;
  if (!text.empty() && text[0] == '[') {
    const auto close = text.find("]:");
    if (close == std::string::npos) return false;
    h = text.substr(1, close - 1);
    p = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos) return false;
    h = text.substr(0, colon);
    p = text.substr(colon + 1);
  }
  if (h.empty() || p.empty() || p.size() > 5) return false;
  for (char c : p) {
    if (c < '0' || c > '9') return false;
  }
  const int v = std::stoi(p);
  if (v > 65535) return false;
  *host = h;
  *port = v;
  return true;
}

// --slurm-sbatch-args: words split on blanks, '...' and "..." kept whole.
bool SplitWords(const std::string& text, std::vector<std::string>* out) {
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (char c : text) {
    if (quote) {
      if (c == quote)
        quote = 0;
      else
        word += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) out->push_back(word);
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (quote) return false;
  if (in_word) out->push_back(word);
  return true;
}

bool IsLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace

const char* ServeUsage() {
  return R"(  serve    the study service (REST API at /api/v1) and the dashboard at /:
           serve [--listen 127.0.0.1:8080] [--db platoonlab.sqlite] [--workers N] [--web web/]
                 [--auth auto|on|off] [--http-threads N] [--max-study-iterations N]
                 [--max-active-studies N] [--trust-proxy ADDR] [--executor local|slurm]
                 [--spool DIR] [--slurm-partition P] [--slurm-account A|owner=A,...]
                 [--slurm-max-running M] [--slurm-chunks-per-task N] [--slurm-sbatch-args '...']
                 [--max-study-cost VEHICLE_STEPS] [--max-chunk-memory MIB] [--summary-cache-mib MIB]
                 [--malloc-arenas N] [--metrics-auth] [--max-connections-per-address N] [--max-idle-connections N]
                 [--max-stored-studies-per-owner N] [--max-stored-mib-per-owner MIB]
                 [--retention-days D] [--request-cpu CORES]
)";
}

bool ParseServeOptions(int argc, char** argv, ServeOptions* out) {
  Args args({"--listen",
             "--db",
             "--workers",
             "--web",
             "--auth",
             "--http-threads",
             "--max-connections-per-address",
             "--max-idle-connections",
             "--max-study-iterations",
             "--max-active-studies",
             "--trust-proxy",
             "--executor",
             "--spool",
             "--slurm-partition",
             "--slurm-account",
             "--slurm-max-running",
             "--slurm-chunks-per-task",
             "--slurm-sbatch-args",
             "--max-study-cost",
             "--max-chunk-memory",
             "--summary-cache-mib",
             "--malloc-arenas",
             "--max-stored-studies-per-owner",
             "--max-stored-mib-per-owner",
             "--retention-days",
             "--request-cpu"},
            {"--metrics-auth"});
  if (!args.Parse(argc, argv, 2)) {
    UsageError("serve", args.error());
    return false;
  }
  http::HttpOptions& http_options = out->http;
  if (!ParseListen(args.Get("--listen", "127.0.0.1:8080"), &http_options.host,
                   &http_options.port)) {
    std::string message = "'";
    message += args.Get("--listen");
    message +=
        "' is not HOST:PORT (e.g. 127.0.0.1:8080, 0.0.0.0:8080, [::1]:8080; "
        "port 0 "
        "picks a free one)";
    UsageError("--listen", message);
    return false;
  }
  const std::string auth_mode = args.Get("--auth", "auto");
  if (auth_mode != "auto" && auth_mode != "on" && auth_mode != "off") {
    std::string message = "'";
    message += auth_mode;
    message += "' is not one of auto, on, off";
    UsageError("--auth", message);
    return false;
  }
  if (args.Has("--trust-proxy")) {
    http_options.trusted_proxy =
        http::CanonicalAddress(args.Get("--trust-proxy"));
    if (http_options.trusted_proxy.empty()) {
      // (Built up with +=: GCC 12 warns about a chain of + here.)
      std::string message = "'";
      message += args.Get("--trust-proxy");
      message += "' is not an IP address (the proxy's, e.g. 127.0.0.1)";
      UsageError("--trust-proxy", message);
      return false;
    }
    // Behind a proxy every client arrives from the proxy's (often loopback)
    // address: never auth off for the whole network.
    if (auth_mode == "off") {
      UsageError("--auth",
                 "--trust-proxy needs auth on (tokens): "
                 "behind a proxy every client would be "
                 "the local user");
      return false;
    }
  }
  out->auth = auth_mode == "on" || !http_options.trusted_proxy.empty() ||
              (auth_mode == "auto" && !IsLoopback(http_options.host));
  // Auth off trusts loopback callers: refuse a rebound Host (421).
  http_options.loopback_host_only = !out->auth;
  out->metrics_auth = args.Has("--metrics-auth");
  long long workers = std::max(1u, std::thread::hardware_concurrency());
  long long http_threads = 32;
  long long per_address = 0;  // 0: three quarters of --http-threads
  jobs::ServiceOptions& service_options = out->service;
  long long max_iterations = service_options.max_study_iterations;
  long long max_active = service_options.max_active_studies;
  if (!ParseIntOption(args, "--workers", 1, 256, &workers) ||
      !ParseIntOption(args, "--http-threads", 2, 1024, &http_threads) ||
      !ParseIntOption(args, "--max-connections-per-address", 0, 1024,
                      &per_address) ||
      !ParseIntOption(args, "--max-study-iterations", 1, INT64_MAX,
                      &max_iterations) ||
      !ParseIntOption(args, "--max-active-studies", 1, 1'000'000,
                      &max_active)) {
    return false;
  }
  out->workers = static_cast<int>(workers);
  out->executor = args.Get("--executor", "local");
  if (out->executor != "local" && out->executor != "slurm") {
    std::string message = "'";
    message += out->executor;
    message += "' is not one of local, slurm";
    UsageError("--executor", message);
    return false;
  }
  jobs::SlurmOptions& slurm = out->slurm;
  long long slurm_running = slurm.max_running;
  long long chunks_per_task = 0;
  if (!ParseIntOption(args, "--slurm-max-running", 1, 100'000,
                      &slurm_running) ||
      !ParseIntOption(args, "--slurm-chunks-per-task", 1,
                      jobs::kMaxChunksPerTask, &chunks_per_task)) {
    return false;
  }
  if (out->executor == "slurm") {
    if (!args.Has("--spool")) {
      UsageError("--spool",
                 "is required with --executor slurm (a folder shared "
                 "with the compute nodes)");
      return false;
    }
    std::error_code ec;
    std::filesystem::create_directories(args.Get("--spool"), ec);
    slurm.spool = std::filesystem::absolute(args.Get("--spool"), ec).string();
    if (ec || !std::filesystem::is_directory(slurm.spool)) {
      std::string message = "'";
      message += args.Get("--spool");
      message += "' is not a folder";
      UsageError("--spool", message);
      return false;
    }
    slurm.partition = args.Get("--slurm-partition");
    slurm.account = args.Get("--slurm-account");
    std::map<std::string, std::string> accounts;
    std::string error;
    if (!jobs::ParseAccountMap(slurm.account, &accounts, &error)) {
      UsageError("--slurm-account", error);
      return false;
    }
    if (!SplitWords(args.Get("--slurm-sbatch-args"), &slurm.sbatch_args)) {
      UsageError("--slurm-sbatch-args", "unbalanced quote");
      return false;
    }
    slurm.max_running = static_cast<int>(slurm_running);
    slurm.chunks_per_task = static_cast<int>(chunks_per_task);
  }
  // Admission by cost (study/cost_model.h): weighted vehicle-steps per study
  // ("1e12" or "1000000000000") and MiB per chunk.
  study::CostLimits& limits = out->limits;
  if (args.Has("--max-study-cost")) {
    const std::string text = args.Get("--max-study-cost");
    double v = 0.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() ||
        r.ptr != text.data() + text.size() || !std::isfinite(v) || v < 1.0) {
      UsageError("--max-study-cost",
                 "'" + text +
                     "' is not a count of vehicle-steps of at least 1 "
                     "(e.g. 1e12)");
      return false;
    }
    limits.max_study_cost = v;
  }
  // The request threads' share of the cores while the local workers
  // simulate (http/cpu_budget.h); 0: no bound.
  if (args.Has("--request-cpu")) {
    const std::string text = args.Get("--request-cpu");
    double v = -1.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() ||
        r.ptr != text.data() + text.size() || !std::isfinite(v) ||
        !(v == 0.0 || (v >= 0.01 && v <= 1024.0))) {
      UsageError("--request-cpu",
                 "'" + text +
                     "' is not a number of cores: 0 (no bound) or 0.01 to "
                     "1024 (e.g. 0.25)");
      return false;
    }
    http_options.request_cpu_cores = v;
  }
  long long chunk_mib = limits.max_chunk_bytes >> 20;
  if (!ParseIntOption(args, "--max-chunk-memory", 1, 1 << 20, &chunk_mib))
    return false;
  limits.max_chunk_bytes = static_cast<int64_t>(chunk_mib) << 20;
  long long cache_mib = api::kSummaryCacheBytes >> 20;
  if (!ParseIntOption(args, "--summary-cache-mib", 1, 1 << 20, &cache_mib))
    return false;
  out->summary_cache_bytes = static_cast<int64_t>(cache_mib) << 20;
  // Without the flag, MALLOC_ARENA_MAX in the environment is glibc's to read.
  long long arenas =
      std::getenv("MALLOC_ARENA_MAX") != nullptr && !args.Has("--malloc-arenas")
          ? 0
          : out->malloc_arenas;
  if (!ParseIntOption(args, "--malloc-arenas", 0, 1024, &arenas)) return false;
  out->malloc_arenas = static_cast<int>(arenas);
  // What one owner keeps (docs/api.md, "Quotas"), and how long dismissed and
  // failed studies are kept.
  long long stored_studies = service_options.max_stored_studies_per_owner;
  long long stored_mib = service_options.max_stored_bytes_per_owner >> 20;
  if (!ParseIntOption(args, "--max-stored-studies-per-owner", 1, 1'000'000'000,
                      &stored_studies) ||
      !ParseIntOption(args, "--max-stored-mib-per-owner", 1, 1ll << 30,
                      &stored_mib)) {
    return false;
  }
  service_options.max_stored_studies_per_owner = stored_studies;
  service_options.max_stored_bytes_per_owner = static_cast<int64_t>(stored_mib)
                                               << 20;
  if (args.Has("--retention-days")) {
    const std::string text = args.Get("--retention-days");
    double v = 0.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() ||
        r.ptr != text.data() + text.size() || !std::isfinite(v) || !(v > 0.0) ||
        v > 36500.0) {
      UsageError("--retention-days",
                 "'" + text +
                     "' is not a number of days in (0, 36500] (e.g. 30, or "
                     "0.5 for 12 hours)");
      return false;
    }
    service_options.retention_days = v;
  }
  service_options.max_study_iterations = max_iterations;
  service_options.max_active_studies = max_active;
  http_options.threads = static_cast<int>(http_threads);
  http_options.max_connections_per_peer = static_cast<int>(per_address);
  long long max_idle = http_options.max_idle_connections;
  if (!ParseIntOption(args, "--max-idle-connections", 1, 100'000, &max_idle))
    return false;
  http_options.max_idle_connections = static_cast<int>(max_idle);
  out->db_path = args.Get("--db", "platoonlab.sqlite");
  out->web = args.Get("--web", "web");
  return true;
}

}  // namespace platoonlab::cli
