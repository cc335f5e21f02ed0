// platoonlab serve: the study service (REST API, durable queue, workers) and
// the dashboard.
#include <malloc.h>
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
#include "cli/serve_options.h"
#include "http/log_text.h"
#include "http/metrics.h"
#include "http/peers.h"
#include "http/server.h"
#include "http/static_files.h"
#include "jobs/claims_builder.h"
#include "jobs/local_executor.h"
#include "jobs/retention_sweep.h"
#include "jobs/slurm_executor.h"
#include "jobs/study_service.h"
#include "simcore/format.h"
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
  // One line of printable text, whatever a client put into it.
  std::fprintf(stderr, "%s platoonlab: %s\n", study::NowUtc().c_str(),
               http::EscapeForLog(line).c_str());
  std::fflush(stderr);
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
  // Serving has ended: a signal no longer calls `stop`, whose objects are
  // about to go (the waiter repeats `stop` until then: see Wait).
  void Served() {
    std::lock_guard<std::mutex> lock(mu_);
    served_ = true;
    cv_.notify_all();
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
    if (served_) {
      LogLine(std::string("got ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
              " while shutting down");
      return;
    }
    LogLine(std::string("got ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
            (serving_ ? ", shutting down" : " during start-up, stopping"));
    if (!serving_ &&
        !cv_.wait_for(lock, kStartUpGrace, [&] { return serving_ || done_; })) {
      LogLine("start-up did not stop in time; exiting");
      std::_Exit(kExitOk);
    }
    // cpp-httplib ignores a stop() that comes before listen() has started:
    // repeat it until the command returns.
    while (serving_ && !done_ && !served_) {
      stop_();
      cv_.wait_for(lock, std::chrono::milliseconds(100),
                   [&] { return done_ || served_; });
    }
  }

  sigset_t signals_;
  std::thread waiter_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool serving_ = false;        // mu_
  bool done_ = false;           // mu_
  bool served_ = false;         // mu_: Listen returned, `stop_` may be gone
  std::function<void()> stop_;  // mu_
  std::atomic<bool> requested_{false};
};

}  // namespace

int ServeCommand(int argc, char** argv) {
  ServeOptions options;
  if (!ParseServeOptions(argc, argv, &options)) return kExitUsage;
  // Before any thread starts: each of glibc's arenas keeps the blocks its
  // threads freed, and with one per thread (32 HTTP threads, the workers, the
  // writer, the refresher) a big study's summaries left ~36 MiB of them
  // resident (bench/rss_bench.sh; docs/api.md, --malloc-arenas).
  if (options.malloc_arenas > 0) mallopt(M_ARENA_MAX, options.malloc_arenas);
  const http::HttpOptions& http_options = options.http;
  const std::string& db_path = options.db_path;
  const std::string& web = options.web;
  const std::string& executor_name = options.executor;
  const bool auth = options.auth;
  jobs::SlurmOptions& slurm = options.slurm;
  if (executor_name == "slurm") {
    std::error_code ec;
    slurm.worker_program =
        std::filesystem::read_symlink("/proc/self/exe", ec).string();
    slurm.log = LogLine;
  }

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
  api::SummaryCache summaries(&reads, options.summary_cache_bytes);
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
    executor = std::make_unique<jobs::LocalExecutor>(options.workers);
  }
  jobs::StudyService service(writer.get(), &reads, executor.get(),
                             options.service, LogLine);
  jobs::ClaimsBuilder claims(writer.get(), &reads, LogLine);
  service.OnSuccessful([&claims](int64_t id) { claims.Add(id); });
  service.OnChunkCommitted(
      [&summaries](std::shared_ptr<const store::ChunkWrite> chunk) {
        summaries.Committed(std::move(chunk));
      });
  std::unique_ptr<jobs::RetentionSweep> retention;
  if (options.service.retention_days > 0) {
    retention = std::make_unique<jobs::RetentionSweep>(
        &service, &reads, options.service.retention_days, LogLine);
  }
  http::HttpMetrics http_metrics;
  api::ApiOptions api_options;
  api_options.auth = auth;
  api_options.metrics_auth = options.metrics_auth;
  api_options.limits = options.limits;
  api_options.transport = {static_cast<int64_t>(http_options.max_body_bytes),
                           static_cast<int64_t>(http_options.max_header_bytes),
                           static_cast<int64_t>(http_options.max_headers),
                           http_options.read_timeout_s,
                           http_options.threads,
                           http_options.PerPeerLimit()};
  api_options.transport.max_idle_connections =
      http_options.max_idle_connections;
  api_options.transport.keep_alive_timeout_s =
      http_options.keep_alive_timeout_s;
  api_options.transport.max_lagging_readers = http_options.LaggingLimit();
  api_options.transport.min_send_rate_bytes_per_s =
      static_cast<int64_t>(http_options.min_send_rate_bytes_s);
  api_options.transport.send_rate_window_s = http_options.send_rate_window_s;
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
  server.ShareCores([ex = executor.get()] { return ex->computing_here(); });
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
  if (retention) retention->Start();
  LogLine(
      "serving " + db_path + " with " +
      (executor_name == "slurm"
           ? "the slurm executor (server id " + slurm.server_id + ", spool " +
                 slurm.spool + ")"
           : std::to_string(options.workers) + " workers") +
      ", auth " + (auth ? "on" : "off") +
      (http_options.trusted_proxy.empty()
           ? ""
           : ", clients named by the proxy at " + http_options.trusted_proxy) +
      (files.enabled() ? ", dashboard from " + files.root() : "") +
      (options.malloc_arenas > 0
           ? ", " + std::to_string(options.malloc_arenas) + " malloc arenas"
           : "") +
      (executor_name != "slurm" && http_options.request_cpu_cores > 0
           ? ", requests on at most " +
                 simcore::FormatNumber(http_options.request_cpu_cores) +
                 " cores while the workers simulate"
           : ""));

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
  stop.Served();  // before `server` goes at the return
  if (retention) retention->Stop();
  service.Shutdown(kShutdownGrace);
  claims.Stop();
  writer->Stop();
  LogLine("stopped");
  return kExitOk;
}

}  // namespace platoonlab::cli
