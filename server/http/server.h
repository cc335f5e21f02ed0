// The only place that knows cpp-httplib: listens, applies the limits, converts
// its requests to api::ApiRequest for the router and back. Debian 12's 0.11.4
// lets chunked and compressed bodies past set_payload_max_length and reads
// header lines without bound, so one pre-routing guard rejects, before any body
// byte is read: Transfer-Encoding (411), Content-Encoding (415), a missing
// Content-Length on POST/PUT/PATCH (411), bodies above max_body_bytes (413) and
// header sections above max_header_bytes (431).
//
// httplib is wrapped, not replaced: a subclass overrides its private virtual
// process_and_close_socket, so each connection runs our own loop: a per-peer
// connection cap (the trusted proxy exempt), our own Stream (a whole-request
// deadline for headers and body, a cap on the header section, waits that end
// when the server stops), and httplib's protected process_request with a
// setup_request hook that takes the client from X-Forwarded-For (only when the
// peer is the trusted proxy), keeps at most one byte range and takes the
// Accept-Encoding away from httplib (we compress ourselves: http/encoding.h).
// A request that is rejected (by the guard or by httplib's parser) closes its
// connection, so its unread body is never parsed as another request.
// With loopback_host_only, a Host that is not a loopback name or address gets
// 421. Framing per RFC 9112: a second Host, or none on HTTP/1.1, gets 400.
// Between requests a connection is parked (http/parker.h) and holds no
// thread; a client that reads its answer too slowly is cut off
// (http/connection_stream.h). Log lines carry the target with sensitive
// query values redacted (http/log_text.h).
#ifndef PLATOONLAB_HTTP_SERVER_H_
#define PLATOONLAB_HTTP_SERVER_H_

#include <algorithm>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "api/router.h"
#include "http/cpu_budget.h"
#include "http/metrics.h"
#include "simcore/status.h"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace platoonlab::http {

using simcore::Status;

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 8080;   // 0: any free port
  int threads = 32;  // [-] connection threads (a fixed pool)
  int queued_connections =
      256;                   // [-] accepted connections waiting for a thread
  int listen_backlog = 512;  // [-] connections the kernel holds before accept
  size_t max_body_bytes = 1 << 20;     // [bytes] 1 MiB
  size_t max_header_bytes = 16 << 10;  // [bytes] the whole header section
  size_t max_headers = 100;            // [-] header fields per request
  int read_timeout_s = 5;              // [s]
  int write_timeout_s = 5;             // [s]
  int keep_alive_timeout_s =
      2;  // [s] idle time before a kept-alive connection closes
  int keep_alive_max_requests = 1000;  // [-] requests per connection
  // [-] connections parked between requests (they hold no thread); more:
  // the longest-idle closes
  int max_idle_connections = 1024;
  // A client that reads an answer slower than it is written is lagging: at
  // most max_lagging_readers answers lag at once (0: half of `threads`), and
  // one that takes less than min_send_rate_bytes_s over send_rate_window_s
  // is cut short and its connection closed.
  int max_lagging_readers = 0;
  size_t min_send_rate_bytes_s = 16 << 10;  // [bytes/s]
  int send_rate_window_s = 2;               // [s]
  int LaggingLimit() const {
    return max_lagging_readers > 0 ? max_lagging_readers
                                   : std::max(1, threads / 2);
  }
  int request_deadline_s = 10;  // [s] from a request's first byte to the end of
                                // its body; then 408 and the connection closes
  // [-] connections one client address may hold at once (more: 503 and
  // closed at once); 0: three quarters of `threads`, so one address cannot
  // hold every thread. Through the trusted proxy the cap counts the proxied
  // client's requests in flight instead.
  int max_connections_per_peer = 0;
  // The cap in force: max_connections_per_peer, or its default.
  int PerPeerLimit() const {
    return max_connections_per_peer > 0 ? max_connections_per_peer
                                        : std::max(1, threads - threads / 4);
  }
  // The reverse proxy's address (canonical, e.g. "127.0.0.1"): its
  // connections are exempt from the per-peer cap and its X-Forwarded-For names
  // the client for logs, limits and the API. Empty: no proxy is trusted and
  // X-Forwarded-For is ignored.
  std::string trusted_proxy;
  // With auth off the server trusts its loopback callers, so a request whose
  // Host is not a loopback name or address (a DNS-rebound page of another
  // site) gets 421 before routing; the address given to --listen itself is
  // also accepted (a specific one, not 0.0.0.0 or ::).
  bool loopback_host_only = false;
  // [cores] the request threads' share of the cores while the local workers
  // simulate (http/cpu_budget.h; 0: no bound), and the CPU time a burst of
  // requests may take at once before the share applies [ms].
  double request_cpu_cores = 0.25;
  int request_cpu_burst_ms = 50;
};

// "localhost", "*.localhost", 127.0.0.0/8 and [::1], with or without a port.
bool IsLoopbackHost(const std::string& host_header);

using LineLog = std::function<void(const std::string&)>;

class HttpServer {
 public:
  HttpServer(const api::Router* router, HttpOptions options,
             HttpMetrics* metrics, LineLog log);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds host:port; `bound_port` receives the port (the chosen one for 0).
  Status Bind(int* bound_port);
  // Serves until Stop(); returns after the last connection thread ended.
  void Listen();
  void Stop();
  // Bounds the request threads' CPU to options.request_cpu_cores while
  // `contended()` (the local workers are simulating); call before Listen.
  void ShareCores(std::function<bool()> contended);

 private:
  void Configure();
  void Dispatch(const httplib::Request& req, httplib::Response& res) const;
  void AnswerException(const httplib::Request& req, httplib::Response& res,
                       std::exception_ptr ep) const;
  void LogExchange(const httplib::Request& req,
                   const httplib::Response& res) const;
  const api::Router* router_;
  HttpOptions options_;
  HttpMetrics* metrics_;
  LineLog log_;
  std::unique_ptr<CpuBudget> budget_;  // outlives the server's threads
  class Wall;  // the httplib::Server subclass (server.cc)
  std::unique_ptr<Wall> server_;
  // Listen's backlog change and Stop's close of the listening socket run on
  // different threads (a signal's thread stops the server): one lock orders
  // them, and a Stop that comes first means Listen does not listen at all.
  std::mutex listen_mu_;
  bool stopped_ = false;
};

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_SERVER_H_
