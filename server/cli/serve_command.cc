// platoonlab serve: the study service (REST API, durable queue, workers) and
// the dashboard.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <mutex>
#include <thread>

#include "api/handlers.h"
#include "api/router.h"
#include "api/summary_cache.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "http/metrics.h"
#include "http/peers.h"
#include "http/server.h"
#include "http/static_files.h"
#include "jobs/claims_builder.h"
#include "jobs/local_executor.h"
#include "jobs/slurm_executor.h"
#include "jobs/study_service.h"
#include "store/writer.h"
#include "study/clock.h"
#include "study/cost_model.h"
#include "study/prometheus_text.h"
#include "study/study_status.h"

namespace platoonlab::cli {
namespace {

// Running chunks get this long after SIGINT/SIGTERM before they are abandoned
// (not committed; a restart runs them again), so that the process exits in < 5
// s.
constexpr auto kShutdownGrace = std::chrono::milliseconds(2500);
// How long a start-up step (opening, migrating, resuming) may take to notice a
// SIGTERM before the process exits without finishing it.
constexpr auto kStartUpGrace = std::chrono::milliseconds(2000);

std::mutex g_log_mu;

void LogLine(const std::string& line) {
  std::lock_guard<std::mutex> lock(g_log_mu);
  std::fprintf(stderr, "%s platoonlab: %s\n", study::NowUtc().c_str(),
               line.c_str());
  std::fflush(stderr);
}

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

std::string MetricsText(jobs::StudyService* service, store::ReadPool* reads,
                        const api::SummaryCache* summaries,
                        const http::HttpMetrics* http) {
  const jobs::StudyService::Stats st = service->stats();
  study::PrometheusText p;
  p.Metric("platoonlab_queue_depth", "Chunks waiting for a worker.", "gauge",
           static_cast<double>(st.pending_chunks));
  p.Metric("platoonlab_chunks_in_flight", "Chunks being run or committed.",
           "gauge", static_cast<double>(st.chunks_in_flight));
  p.Metric("platoonlab_workers", "Simulation worker threads.", "gauge",
           st.workers);
  p.Metric("platoonlab_iterations_per_second",
           "Iterations committed per second over the last 10 s.", "gauge",
           st.iterations_per_second);
  p.Metric("platoonlab_iterations_committed_total",
           "Iterations committed since start.", "counter",
           static_cast<double>(st.iterations_committed));
  p.Metric("platoonlab_writer_batches_total",
           "Write transactions of the writer connection.", "counter",
           static_cast<double>(st.writer_batches));
  p.Metric("platoonlab_writer_ops_total",
           "Write operations (chunks, studies, ...) committed.", "counter",
           static_cast<double>(st.writer_ops));
  p.Metric("platoonlab_summary_cache_bytes",
           "Bytes held by the summary cache (documents and aggregations).",
           "gauge", static_cast<double>(summaries->bytes()));
  p.Metric("platoonlab_summary_cache_evictions_total",
           "Summaries evicted from the cache (least recently used first).",
           "counter", static_cast<double>(summaries->evictions()));
  p.Metric("platoonlab_storage_degraded",
           "1 while a storage fault holds commits back (see /healthz).",
           "gauge", st.storage.fault != store::StorageFault::kNone ? 1 : 0);
  p.Metric("platoonlab_storage_waiting_ops",
           "Durable writes (chunk commits, attempts) waiting for a storage "
           "fault to pass.",
           "gauge", static_cast<double>(st.storage.waiting_ops));
  p.Family("platoonlab_storage_faults_total",
           "Write transactions that met a storage fault (rolled back, tried "
           "again).",
           "counter");
  for (const auto& [kind, n] :
       {std::pair<const char*, uint64_t>{"locked", st.storage.faults_locked},
        {"disk_full", st.storage.faults_disk_full},
        {"io", st.storage.faults_io}}) {
    p.Sample("platoonlab_storage_faults_total", {{"kind", kind}},
             static_cast<double>(n));
  }
  std::map<study::StudyStatus, int64_t> by_status;
  (void)reads->With(
      [&](store::StudyStore& s) { return s.CountByStatus(&by_status); });
  p.Family("platoonlab_studies", "Studies by status.", "gauge");
  for (study::StudyStatus status : study::kAllStudyStatuses) {
    p.Sample("platoonlab_studies", {{"status", study::Name(status)}},
             static_cast<double>(by_status[status]));
  }
  return p.str() + service->executor()->MetricsText() + http->Text();
}

// The thread that waits for SIGINT/SIGTERM. Before the server is serving,
// the main thread checks requested() between start-up steps; if a step does
// not return within kStartUpGrace (a migration waiting for a lock), the
// process exits at once, which is safe: every write is a transaction and no
// chunk has run yet.
class ShutdownSignal {
 public:
  ShutdownSignal() {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals_, nullptr);
    waiter_ = std::thread([this] { Wait(); });
  }
  ~ShutdownSignal() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
      cv_.notify_all();
    }
    if (!requested_) pthread_kill(waiter_.native_handle(), SIGTERM);
    waiter_.join();
  }
  bool requested() const { return requested_.load(); }
  // From now on a signal calls `stop` (once); if one came already, at once.
  void Serving(std::function<void()> stop) {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = std::move(stop);
    serving_ = true;
    cv_.notify_all();
    if (requested_) stop_();
  }
  int ExitDuringStartUp() {
    LogLine("stopped during start-up");
    return kExitOk;
  }

 private:
  void Wait() {
    int sig = 0;
    sigwait(&signals_, &sig);
    std::unique_lock<std::mutex> lock(mu_);
    if (done_) return;  // the command is returning by itself
    requested_ = true;
    LogLine(std::string("got ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
            (serving_ ? ", shutting down" : " during start-up, stopping"));
    if (!serving_ &&
        !cv_.wait_for(lock, kStartUpGrace, [&] { return serving_ || done_; })) {
      LogLine("start-up did not stop in time; exiting");
      std::_Exit(kExitOk);
    }
    // cpp-httplib ignores a stop() that comes before listen() has started:
    // repeat it until the command returns.
    while (serving_ && !done_) {
      stop_();
      cv_.wait_for(lock, std::chrono::milliseconds(100), [&] { return done_; });
    }
  }

  sigset_t signals_;
  std::thread waiter_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool serving_ = false;        // mu_
  bool done_ = false;           // mu_
  std::function<void()> stop_;  // mu_
  std::atomic<bool> requested_{false};
};

}  // namespace

int ServeCommand(int argc, char** argv) {
  Args args({"--listen",
             "--db",
             "--workers",
             "--web",
             "--auth",
             "--http-threads",
             "--max-connections-per-address",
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
             "--summary-cache-mib"},
            {"--metrics-auth"});
  if (!args.Parse(argc, argv, 2)) return UsageError("serve", args.error());
  http::HttpOptions http_options;
  if (!ParseListen(args.Get("--listen", "127.0.0.1:8080"), &http_options.host,
                   &http_options.port)) {
    std::string message = "'";
    message += args.Get("--listen");
    message +=
        "' is not HOST:PORT (e.g. 127.0.0.1:8080, 0.0.0.0:8080, [::1]:8080; "
        "port 0 "
        "picks a free one)";
    return UsageError("--listen", message);
  }
  const std::string auth_mode = args.Get("--auth", "auto");
  if (auth_mode != "auto" && auth_mode != "on" && auth_mode != "off") {
    std::string message = "'";
    message += auth_mode;
    message += "' is not one of auto, on, off";
    return UsageError("--auth", message);
  }
  if (args.Has("--trust-proxy")) {
    http_options.trusted_proxy =
        http::CanonicalAddress(args.Get("--trust-proxy"));
    if (http_options.trusted_proxy.empty()) {
      // (Built up with +=: GCC 12 warns about a chain of + here.)
      std::string message = "'";
      message += args.Get("--trust-proxy");
      message += "' is not an IP address (the proxy's, e.g. 127.0.0.1)";
      return UsageError("--trust-proxy", message);
    }
    // Behind a proxy every client arrives from the proxy's (often loopback)
    // address: never auth off for the whole network.
    if (auth_mode == "off") {
      return UsageError("--auth",
                        "--trust-proxy needs auth on (tokens): "
                        "behind a proxy every client would be "
                        "the local user");
    }
  }
  const bool auth = auth_mode == "on" || !http_options.trusted_proxy.empty() ||
                    (auth_mode == "auto" && !IsLoopback(http_options.host));
  long long workers = std::max(1u, std::thread::hardware_concurrency());
  long long http_threads = 32;
  long long per_address = 0;  // 0: three quarters of --http-threads
  jobs::ServiceOptions service_options;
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
    return kExitUsage;
  }
  const std::string executor_name = args.Get("--executor", "local");
  if (executor_name != "local" && executor_name != "slurm") {
    std::string message = "'";
    message += executor_name;
    message += "' is not one of local, slurm";
    return UsageError("--executor", message);
  }
  jobs::SlurmOptions slurm;
  long long slurm_running = slurm.max_running;
  long long chunks_per_task = 0;
  if (!ParseIntOption(args, "--slurm-max-running", 1, 100'000,
                      &slurm_running) ||
      !ParseIntOption(args, "--slurm-chunks-per-task", 1,
                      jobs::kMaxChunksPerTask, &chunks_per_task)) {
    return kExitUsage;
  }
  if (executor_name == "slurm") {
    if (!args.Has("--spool")) {
      return UsageError("--spool",
                        "is required with --executor slurm (a folder shared "
                        "with the compute nodes)");
    }
    std::error_code ec;
    std::filesystem::create_directories(args.Get("--spool"), ec);
    slurm.spool = std::filesystem::absolute(args.Get("--spool"), ec).string();
    if (ec || !std::filesystem::is_directory(slurm.spool)) {
      std::string message = "'";
      message += args.Get("--spool");
      message += "' is not a folder";
      return UsageError("--spool", message);
    }
    slurm.partition = args.Get("--slurm-partition");
    slurm.account = args.Get("--slurm-account");
    std::map<std::string, std::string> accounts;
    std::string error;
    if (!jobs::ParseAccountMap(slurm.account, &accounts, &error))
      return UsageError("--slurm-account", error);
    if (!SplitWords(args.Get("--slurm-sbatch-args"), &slurm.sbatch_args))
      return UsageError("--slurm-sbatch-args", "unbalanced quote");
    slurm.max_running = static_cast<int>(slurm_running);
    slurm.chunks_per_task = static_cast<int>(chunks_per_task);
    slurm.worker_program =
        std::filesystem::read_symlink("/proc/self/exe", ec).string();
    slurm.log = LogLine;
  }
  // Admission by cost (study/cost_model.h): weighted vehicle-steps per study
  // ("1e12" or "1000000000000") and MiB per chunk.
  study::CostLimits limits;
  if (args.Has("--max-study-cost")) {
    const std::string text = args.Get("--max-study-cost");
    double v = 0.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() ||
        r.ptr != text.data() + text.size() || !std::isfinite(v) || v < 1.0) {
      return UsageError("--max-study-cost",
                        "'" + text +
                            "' is not a count of vehicle-steps of at least 1 "
                            "(e.g. 1e12)");
    }
    limits.max_study_cost = v;
  }
  long long chunk_mib = limits.max_chunk_bytes >> 20;
  if (!ParseIntOption(args, "--max-chunk-memory", 1, 1 << 20, &chunk_mib))
    return kExitUsage;
  limits.max_chunk_bytes = static_cast<int64_t>(chunk_mib) << 20;
  long long cache_mib = api::kSummaryCacheBytes >> 20;
  if (!ParseIntOption(args, "--summary-cache-mib", 1, 1 << 20, &cache_mib))
    return kExitUsage;
  service_options.max_study_iterations = max_iterations;
  service_options.max_active_studies = max_active;
  http_options.threads = static_cast<int>(http_threads);
  http_options.max_connections_per_peer = static_cast<int>(per_address);
  const std::string db_path = args.Get("--db", "platoonlab.sqlite");
  const std::string web = args.Get("--web", "web");

  // SIGINT/SIGTERM go to one thread that stops the server, from the first
  // moment on: a signal during start-up (migrations, resume) is honoured too.
  // Every other thread inherits this mask.
  ShutdownSignal stop;
  signal(SIGPIPE, SIG_IGN);

  std::unique_ptr<store::Writer> writer;
  simcore::Status s = store::Writer::Open(db_path, &writer);
  if (!s.ok()) {
    std::cerr << "platoonlab: --db " << db_path << ": " << s.message() << "\n";
    return kExitFailure;
  }
  if (stop.requested()) return stop.ExitDuringStartUp();
  store::ReadPool reads(db_path);
  api::SummaryCache summaries(&reads, static_cast<int64_t>(cache_mib) << 20);
  std::unique_ptr<jobs::ChunkExecutor> executor;
  if (executor_name == "slurm") {
    s = reads.With(
        [&](store::StudyStore& st) { return st.ServerId(&slurm.server_id); });
    if (!s.ok()) {
      std::cerr << "platoonlab: --db " << db_path << ": " << s.message()
                << "\n";
      return kExitFailure;
    }
    executor = std::make_unique<jobs::SlurmExecutor>(slurm);
  } else {
    executor = std::make_unique<jobs::LocalExecutor>(static_cast<int>(workers));
  }
  jobs::StudyService service(writer.get(), &reads, executor.get(),
                             service_options, LogLine);
  jobs::ClaimsBuilder claims(writer.get(), &reads, LogLine);
  service.OnSuccessful([&claims](int64_t id) { claims.Add(id); });
  http::HttpMetrics http_metrics;
  api::ApiOptions api_options;
  api_options.auth = auth;
  api_options.metrics_auth = args.Has("--metrics-auth");
  api_options.limits = limits;
  api_options.transport = {static_cast<int64_t>(http_options.max_body_bytes),
                           static_cast<int64_t>(http_options.max_header_bytes),
                           static_cast<int64_t>(http_options.max_headers),
                           http_options.read_timeout_s,
                           http_options.threads,
                           http_options.PerPeerLimit()};
  // Auth off trusts loopback callers: refuse a rebound Host (421).
  http_options.loopback_host_only = !auth;
  api_options.metrics_text = [&] {
    return MetricsText(&service, &reads, &summaries, &http_metrics);
  };
  api::Handlers handlers(&service, &reads, &summaries, api_options);
  api::Router router;
  handlers.Register(&router);
  router.SetErrorLog(LogLine);
  http::StaticFiles files(web);
  if (files.enabled()) {
    router.SetFallback(
        [&files](api::ApiRequest& req) { return files.Serve(req); });
  } else {
    LogLine("--web " + web + " is not a folder: serving the API only");
  }
  http::HttpServer server(&router, http_options, &http_metrics, LogLine);
  int port = 0;
  s = server.Bind(&port);
  if (!s.ok()) {
    std::cerr << "platoonlab: " << s.field() << ": " << s.message() << "\n";
    return kExitFailure;
  }
  if (stop.requested()) return stop.ExitDuringStartUp();
  s = claims.Start();
  if (s.ok()) s = service.Start([&stop] { return stop.requested(); });
  if (!s.ok()) {
    std::cerr << "platoonlab: --db " << db_path << ": " << s.message() << "\n";
    return kExitFailure;
  }
  if (stop.requested()) return stop.ExitDuringStartUp();
  LogLine(
      "serving " + db_path + " with " +
      (executor_name == "slurm"
           ? "the slurm executor (server id " + slurm.server_id + ", spool " +
                 slurm.spool + ")"
           : std::to_string(workers) + " workers") +
      ", auth " + (auth ? "on" : "off") +
      (http_options.trusted_proxy.empty()
           ? ""
           : ", clients named by the proxy at " + http_options.trusted_proxy) +
      (files.enabled() ? ", dashboard from " + files.root() : ""));

  stop.Serving([&server] { server.Stop(); });
  const std::string shown =
      http_options.host == "0.0.0.0" || http_options.host == "::"
          ? "127.0.0.1"
          : http_options.host;
  const std::string url_host =
      shown.find(':') != std::string::npos ? "[" + shown + "]" : shown;
  std::printf("platoonlab: dashboard at http://%s:%d/\n", url_host.c_str(),
              port);
  std::fflush(stdout);

  if (!stop.requested()) server.Listen();
  service.Shutdown(kShutdownGrace);
  claims.Stop();
  writer->Stop();
  LogLine("stopped");
  return kExitOk;
}

}  // namespace platoonlab::cli
