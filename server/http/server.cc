#include "http/server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>

#include "api/problem.h"

namespace platoonlab::http {
namespace {

using Clock = std::chrono::steady_clock;

// Per connection thread: when the current request's headers were complete, and
// which route answered it (for the log line and the metrics).
thread_local Clock::time_point t_started;
thread_local bool t_has_started = false;
thread_local std::string t_route;

// A fixed number of threads and a bounded queue: when every thread is busy and
// the queue is full, the accept loop waits (the kernel's backlog holds the
// rest).
class BoundedPool : public httplib::TaskQueue {
 public:
  BoundedPool(int threads, int capacity)
      : capacity_(static_cast<size_t>(capacity)) {
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { Work(); });
  }
  ~BoundedPool() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    std::unique_lock<std::mutex> lock(mu_);
    space_cv_.wait(lock, [&] { return shutdown_ || jobs_.size() < capacity_; });
    jobs_.push_back(std::move(fn));
    job_cv_.notify_one();
  }

  void shutdown() override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (shutdown_ && threads_.empty()) return;
      shutdown_ = true;
      job_cv_.notify_all();
      space_cv_.notify_all();
    }
    for (auto& t : threads_) {
      if (t.joinable()) t.join();
    }
    threads_.clear();
  }

 private:
  void Work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock<std::mutex> lock(mu_);
        job_cv_.wait(lock, [&] { return shutdown_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // shut down and drained
        fn = std::move(jobs_.front());
        jobs_.pop_front();
        space_cv_.notify_one();
      }
      fn();
    }
  }

  const size_t capacity_;
  std::mutex mu_;
  std::condition_variable job_cv_, space_cv_;
  std::deque<std::function<void()>> jobs_;  // guarded by mu_
  bool shutdown_ = false;                   // guarded by mu_
  std::vector<std::thread> threads_;
};

// httplib 0.11.4 listens with a backlog of 5 (compiled into the library): under
// load, new connections' SYNs are dropped and retried by clients only after 1
// s. Calling listen() again on the bound socket raises the backlog (Linux).
class BacklogServer : public httplib::Server {
 public:
  void RaiseBacklog(int backlog) {
    const socket_t sock = svr_sock_;
    if (sock != INVALID_SOCKET) ::listen(sock, backlog);
  }
};

void SetProblem(httplib::Response& res, int status, const std::string& detail) {
  res.status = status;
  res.set_content(api::ProblemBody(status, detail), api::kProblemContentType);
}

// What httplib puts among the headers itself; a client's copies are ignored.
bool IsPseudoHeader(const std::string& lower) {
  return lower == "remote_addr" || lower == "remote_port" ||
         lower == "local_addr" || lower == "local_port";
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) {
    return static_cast<char>(std::tolower(c));
  });
  return s;
}

bool IsIpv4Loopback(const std::string& h) {
  // Four decimal octets, the first 127.
  int parts = 0, value = -1;
  std::string first;
  for (size_t i = 0; i <= h.size(); ++i) {
    if (i == h.size() || h[i] == '.') {
      if (value < 0 || value > 255) return false;
      if (parts == 0 && value != 127) return false;
      ++parts;
      value = -1;
      continue;
    }
    if (!std::isdigit(static_cast<unsigned char>(h[i]))) return false;
    value = (value < 0 ? 0 : value * 10) + (h[i] - '0');
    if (value > 255) return false;
  }
  return parts == 4;
}

// The Host names the address the server listens on (a specific one, not a
// wildcard): an address typed by the user, never a rebound DNS name.
bool IsListenHost(const std::string& host_header, const std::string& listen) {
  if (listen.empty() || listen == "0.0.0.0" || listen == "::") return false;
  std::string h = Lower(host_header);
  if (!h.empty() && h[0] == '[') {
    const size_t close = h.find(']');
    return close != std::string::npos &&
           h.substr(1, close - 1) == Lower(listen);
  }
  return h.substr(0, h.find(':')) == Lower(listen);
}

}  // namespace

bool IsLoopbackHost(const std::string& host_header) {
  std::string h = Lower(host_header);
  if (!h.empty() && h[0] == '[') {
    const size_t close = h.find(']');
    if (close == std::string::npos) return false;
    const std::string rest = h.substr(close + 1);
    if (!rest.empty() && rest[0] != ':') return false;
    return h.substr(1, close - 1) == "::1";
  }
  const size_t colon = h.find(':');
  if (colon != std::string::npos) {
    const std::string port = h.substr(colon + 1);
    if (!std::all_of(port.begin(), port.end(),
                     [](unsigned char c) { return std::isdigit(c); }))
      return false;
    h = h.substr(0, colon);
  }
  if (!h.empty() && h.back() == '.') h.pop_back();
  const std::string suffix = ".localhost";
  return h == "localhost" ||
         (h.size() > suffix.size() &&
          h.compare(h.size() - suffix.size(), suffix.size(), suffix) == 0) ||
         IsIpv4Loopback(h);
}

HttpServer::HttpServer(const api::Router* router, HttpOptions options,
                       HttpMetrics* metrics, LineLog log)
    : router_(router),
      options_(std::move(options)),
      metrics_(metrics),
      log_(std::move(log)),
      server_(std::make_unique<BacklogServer>()) {
  Configure();
}

HttpServer::~HttpServer() = default;

void HttpServer::Configure() {
  httplib::Server& s = *server_;
  const HttpOptions o = options_;
  s.new_task_queue = [o] {
    return new BoundedPool(o.threads, o.queued_connections);
  };
  s.set_payload_max_length(o.max_body_bytes);
  s.set_read_timeout(o.read_timeout_s, 0);
  s.set_write_timeout(o.write_timeout_s, 0);
  s.set_keep_alive_timeout(o.keep_alive_timeout_s);
  s.set_keep_alive_max_count(static_cast<size_t>(o.keep_alive_max_requests));
  s.set_tcp_nodelay(true);

  // The guard: framing and size limits, before any body byte is read.
  s.set_pre_routing_handler([o](const httplib::Request& req,
                                httplib::Response& res) {
    t_started = Clock::now();
    t_has_started = true;
    t_route = "guard";
    auto reject = [&](int status, const std::string& detail) {
      SetProblem(res, status, detail);
      res.set_header("Connection", "close");
      return httplib::Server::HandlerResponse::Handled;
    };
    size_t header_bytes = 0;
    for (const auto& [k, v] : req.headers)
      header_bytes += k.size() + v.size() + 4;
    if (req.headers.size() > o.max_headers + 4 ||
        header_bytes > o.max_header_bytes) {
      return reject(
          431,
          "the request's header section has " + std::to_string(header_bytes) +
              " bytes in " + std::to_string(req.headers.size()) +
              " fields; the limits are " + std::to_string(o.max_header_bytes) +
              " bytes and " + std::to_string(o.max_headers) + " fields");
    }
    if (o.loopback_host_only && req.has_header("Host") &&
        !IsLoopbackHost(req.get_header_value("Host")) &&
        !IsListenHost(req.get_header_value("Host"), o.host)) {
      std::string host = req.get_header_value("Host");
      if (host.size() > 60) host = host.substr(0, 60) + "...";
      return reject(421, "Host '" + host +
                             "' is not a loopback name or address; with auth "
                             "off this server answers only requests for "
                             "localhost, 127.0.0.1 or [::1]");
    }
    if (req.has_header("Transfer-Encoding")) {
      return reject(411,
                    "Transfer-Encoding request bodies are not accepted; send "
                    "the body with "
                    "Content-Length (at most " +
                        std::to_string(o.max_body_bytes) + " bytes)");
    }
    if (req.has_header("Content-Encoding")) {
      return reject(415, "Content-Encoding '" +
                             req.get_header_value("Content-Encoding") +
                             "' is not accepted; send the body uncompressed");
    }
    const size_t lengths = req.get_header_value_count("Content-Length");
    if (lengths > 1)
      return reject(400, "Content-Length is given more than once");
    if (lengths == 1) {
      const std::string v = req.get_header_value("Content-Length");
      if (v.empty() || v.size() > 18 ||
          !std::all_of(v.begin(), v.end(),
                       [](unsigned char c) { return std::isdigit(c); })) {
        return reject(400, "Content-Length '" + v.substr(0, 40) +
                               "' is not a byte count");
      }
      if (std::stoull(v) > o.max_body_bytes) {
        return reject(413, "the body has " + v + " bytes; the limit is " +
                               std::to_string(o.max_body_bytes) + " bytes");
      }
    } else if (req.method == "POST" || req.method == "PUT" ||
               req.method == "PATCH") {
      return reject(411, req.method + " needs a Content-Length (at most " +
                             std::to_string(o.max_body_bytes) + " bytes)");
    }
    if (req.has_header("Expect") &&
        Lower(req.get_header_value("Expect")) != "100-continue") {
      return reject(417, "Expect '" +
                             req.get_header_value("Expect").substr(0, 40) +
                             "' is not supported");
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  // Everything that passed the guard goes to the router.
  auto dispatch = [this](const httplib::Request& req, httplib::Response& res) {
    api::ApiRequest a;
    a.method = req.method;
    a.path = req.path;
    a.remote_addr = req.remote_addr;  // the socket's peer
    for (const auto& [k, v] : req.params) a.query.emplace(k, v);
    for (const auto& [k, v] : req.headers) {
      std::string lower = Lower(k);
      if (IsPseudoHeader(lower)) continue;
      a.headers.emplace(std::move(lower),
                        v);  // the first of repeated fields wins
    }
    a.body = req.body;
    std::string route;
    api::ApiResponse r = router_->Dispatch(a, &route);
    t_route = route;
    res.status = r.status;
    for (auto& [k, v] : r.headers) res.set_header(k, v);
    if (r.stream) {
      auto stream = std::move(r.stream);
      res.set_chunked_content_provider(
          r.content_type, [stream](size_t, httplib::DataSink& sink) {
            const bool ok = stream([&](std::string_view piece) {
              return sink.write(piece.data(), piece.size());
            });
            if (ok) sink.done();
            return ok;
          });
    } else if (r.status != 304 && r.status != 204) {
      res.set_content(std::move(r.body), r.content_type);
    }
  };
  const std::string all = ".*";
  s.Get(all, dispatch);
  s.Post(all, dispatch);
  s.Put(all, dispatch);
  s.Patch(all, dispatch);
  s.Delete(all, dispatch);
  s.Options(all, dispatch);

  // httplib's own answers (400 for a bad request line, 413, 414 ...) get the
  // envelope too.
  s.set_error_handler(httplib::Server::HandlerWithResponse(
      [](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty())
          return httplib::Server::HandlerResponse::Unhandled;
        SetProblem(res, res.status,
                   res.status == 400   ? "the request is not valid HTTP/1.1"
                   : res.status == 413 ? "the body is above the size limit"
                   : res.status == 414 ? "the request target is too long"
                                       : api::StatusTitle(res.status));
        return httplib::Server::HandlerResponse::Handled;
      }));
  s.set_exception_handler([this](const httplib::Request& req,
                                 httplib::Response& res,
                                 std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    // The message stays in the log; the answer carries only the id.
    const std::string id = api::NewRequestId();
    log_("request " + id + " " + req.method + " " + req.path.substr(0, 200) +
         ": 500 " + what);
    res.status = 500;
    res.set_header("X-Request-Id", id);
    res.set_content(
        api::ProblemBody(500,
                         "internal error; the server's log has the details "
                         "under request id " +
                             id,
                         {}, id),
        api::kProblemContentType);
  });
  s.set_logger([this](const httplib::Request& req,
                      const httplib::Response& res) {
    const double seconds =
        t_has_started
            ? std::chrono::duration<double>(Clock::now() - t_started).count()
            : 0.0;
    const std::string route = t_has_started ? t_route : "invalid";
    t_has_started = false;
    metrics_->Observe(route, req.method.empty() ? "-" : req.method, res.status,
                      seconds);
    std::string target = req.target.empty() ? req.path : req.target;
    if (target.size() > 200) target = target.substr(0, 200) + "...";
    char ms[32];
    std::snprintf(ms, sizeof ms, "%.2f", seconds * 1000.0);
    const std::string& peer = req.remote_addr.empty() ? "-" : req.remote_addr;
    log_("http " + peer + " \"" + req.method + " " + target + "\" " +
         std::to_string(res.status) + " " + ms + " ms route=" + route);
  });
}

Status HttpServer::Bind(int* bound_port) {
  if (options_.port == 0) {
    const int port = server_->bind_to_any_port(options_.host);
    if (port <= 0) {
      return Status::InvalidArgument("--listen",
                                     "cannot bind " + options_.host + ":0");
    }
    *bound_port = port;
    return Status::Ok();
  }
  if (!server_->bind_to_port(options_.host, options_.port)) {
    return Status::InvalidArgument(
        "--listen", "cannot bind " + options_.host + ":" +
                        std::to_string(options_.port) +
                        " (in use, or not an address of this host)");
  }
  *bound_port = options_.port;
  return Status::Ok();
}

void HttpServer::Listen() {
  static_cast<BacklogServer*>(server_.get())
      ->RaiseBacklog(options_.listen_backlog);
  server_->listen_after_bind();
}

void HttpServer::Stop() { server_->stop(); }

}  // namespace platoonlab::http
