#include "http/server.h"

#include <httplib.h>
#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "api/problem.h"
#include "http/connection_stream.h"
#include "http/encoding.h"
#include "http/log_text.h"
#include "http/parker.h"
#include "http/peers.h"
#include "http/ranges.h"

namespace platoonlab::http {
namespace {

using Clock = std::chrono::steady_clock;

// What one request carries from one httplib hook to the next; they all run
// on the connection's thread, one after the other, inside Wall's connection
// loop, which points t_exchange at the current request's.
struct Exchange {
  Clock::time_point started;  // when the guard saw the headers complete
  bool has_started = false;
  std::string route;     // which route answered (log line, metrics)
  bool proxied = false;  // the peer is the trusted proxy
  bool gzip = false;     // the client accepts gzip (we compress, not httplib)
  std::optional<ByteRange> range;  // the one range asked for, if any
  bool close = false;  // rejected: close the connection after the answer
  std::string counted_client;  // a proxied client's place in `clients_`
  const ConnectionStream* stream = nullptr;  // the connection it came on
  // Its connection's slot in the per-peer count, while it holds one.
  bool* slot_counted = nullptr;
  const std::string* peer = nullptr;
};
thread_local Exchange* t_exchange = nullptr;

// A fixed number of threads and a bounded queue: when every thread is busy and
// the queue is full, the accept loop waits (the kernel's backlog holds the
// rest). A job serves the requests whose bytes are there, then parks its
// connection (http/parker.h) and ends.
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

  // A parked connection whose next request has come: queued whatever the
  // queue's length (the parker bounds how many there are); false once the
  // pool shuts down.
  bool Resume(std::function<void()> fn) {
    std::lock_guard<std::mutex> lock(mu_);
    if (shutdown_) return false;
    jobs_.push_back(std::move(fn));
    job_cv_.notify_one();
    return true;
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
    pthread_setname_np(pthread_self(), "pl-http");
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

// What httplib's listen loop owns and shuts down when the server stops: the
// parker first (no more resumes; parked connections close), then the pool.
class PoolHandle : public httplib::TaskQueue {
 public:
  PoolHandle(std::shared_ptr<BoundedPool> pool, ConnectionParker* parker)
      : pool_(std::move(pool)), parker_(parker) {}
  ~PoolHandle() override { shutdown(); }
  void enqueue(std::function<void()> fn) override {
    pool_->enqueue(std::move(fn));
  }
  void shutdown() override {
    parker_->Stop();
    pool_->shutdown();
  }

 private:
  std::shared_ptr<BoundedPool> pool_;
  ConnectionParker* parker_;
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

// Every value of a (possibly repeated) header field, comma-joined as RFC 9110
// section 5.3 allows.
std::string JoinedHeader(const httplib::Request& req, const char* name) {
  std::string out;
  const size_t n = req.get_header_value_count(name);
  for (size_t i = 0; i < n; ++i) {
    if (i) out += ", ";
    out += req.get_header_value(name, i);
  }
  return out;
}

// A whole response written by hand where httplib has none to give: a
// connection over the per-peer cap, a request past its deadline.
void WriteCanned(int fd, int status, const std::string& detail,
                 const std::vector<std::string>& extra_headers = {}) {
  const std::string body = api::ProblemBody(status, detail);
  std::string out = "HTTP/1.1 " + std::to_string(status) + " " +
                    api::StatusTitle(status) +
                    "\r\nContent-Type: " + api::kProblemContentType +
                    "\r\nContent-Length: " + std::to_string(body.size()) +
                    "\r\nConnection: close\r\n";
  for (const std::string& h : extra_headers) out += h + "\r\n";
  out += "\r\n" + body;
  // The socket's buffer takes this at once; a client that reads nothing
  // loses it rather than holding the thread.
  (void)::send(fd, out.data(), out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

// Discards what the client has already sent, without waiting: a close()
// with unread bytes sends a reset, which can destroy the answer before the
// client has read it.
void DiscardPending(int fd) {
  char scratch[16384];
  for (int i = 0; i < 64; ++i) {
    if (::recv(fd, scratch, sizeof scratch, MSG_DONTWAIT) <= 0) return;
  }
}

// After an answer that leaves part of the request unread (413, 411 ...): no
// more answers on this connection, but the client's remaining bytes are read
// and dropped for up to 1 s (or 8 MiB) so that it sees the answer, not a reset.
void LingeringClose(int fd, const std::atomic<socket_t>& listening) {
  ::shutdown(fd, SHUT_WR);
  const auto until = Clock::now() + std::chrono::seconds(1);
  size_t dropped = 0;
  char scratch[16384];
  while (dropped < (8u << 20) && listening != INVALID_SOCKET) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        until - Clock::now());
    if (left.count() <= 0) return;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(std::min<long>(left.count(), 100))) < 0)
      return;
    if (!(p.revents & (POLLIN | POLLHUP | POLLERR))) continue;
    const ssize_t n = ::recv(fd, scratch, sizeof scratch, MSG_DONTWAIT);
    if (n <= 0) return;
    dropped += static_cast<size_t>(n);
  }
}

// The query of `target` as httplib decodes it, except that a pair splits at
// its first '=' only: "?owner=x=alice" is owner "x=alice" (httplib 0.11.4
// takes the last piece, "alice").
httplib::Params QueryParams(const std::string& target) {
  httplib::Params params;
  const size_t q = target.find('?');
  if (q == std::string::npos) return params;
  std::string_view query(target);
  query.remove_prefix(q + 1);
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const size_t eq = pair.find('=');
    const std::string key(pair.substr(0, eq));
    const std::string value(eq == std::string_view::npos ? std::string_view()
                                                         : pair.substr(eq + 1));
    if (!key.empty()) {
      params.emplace(httplib::detail::decode_url(key, true),
                     httplib::detail::decode_url(value, true));
    }
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return params;
}

std::string HeaderOf(const api::ApiResponse& r, const std::string& name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) return v;
  }
  return {};
}

// A body of known size read on demand (a static file): the one byte range
// asked for (206, or 416), else all of it, never compressed, from a bounded
// buffer whatever its size.
void DeliverSized(const httplib::Request& req, api::ApiResponse r,
                  const Exchange* ex, httplib::Response& res) {
  const uint64_t size = r.sized_length;
  Slice slice{0, size};
  res.status = r.status;
  res.set_header("Accept-Ranges", "bytes");
  const std::string etag = HeaderOf(r, "ETag");
  const std::string if_range = req.get_header_value("If-Range");
  if (ex && ex->range && r.status == 200 &&
      (if_range.empty() || (!etag.empty() && if_range == etag))) {
    std::optional<Slice> s = Resolve(*ex->range, size);
    if (!s) {
      SetProblem(res, 416,
                 "the range is outside the " + std::to_string(size) +
                     "-byte entity (one range per request; bytes=FIRST-LAST, "
                     "FIRST- or -SUFFIX)");
      res.set_header("Content-Range", "bytes */" + std::to_string(size));
      return;
    }
    slice = *s;
    res.status = 206;
    res.set_header("Content-Range", ContentRange(slice, size));
  }
  for (auto& [k, v] : r.headers) res.set_header(k, v);
  if (slice.length == 0) return;
  auto read = std::move(r.sized);
  const uint64_t base = slice.offset;
  res.set_content_provider(
      static_cast<size_t>(slice.length), r.content_type,
      [read, base](size_t offset, size_t length, httplib::DataSink& sink) {
        return read(base + offset, length, [&](std::string_view piece) {
          return sink.write(piece.data(), piece.size());
        });
      });
}

// The router's answer as httplib's response: the one byte range if the
// client asked for one (206, or 416 when it is outside the entity), else the
// whole body, gzip-compressed at level 1 when the client accepts gzip.
void Deliver(const httplib::Request& req, api::ApiResponse r,
             const Exchange* ex, httplib::Response& res) {
  if (r.sized && r.sized_length > 0 && (r.status == 200 || r.status == 206)) {
    DeliverSized(req, std::move(r), ex, res);
    return;
  }
  const bool whole_body = !r.stream && r.status == 200 &&
                          (req.method == "GET" || req.method == "HEAD");
  if (whole_body) r.SetHeader("Accept-Ranges", "bytes");
  std::string etag = HeaderOf(r, "ETag");
  bool ranged = false;
  if (whole_body && ex && ex->range) {
    // If-Range (RFC 9110 section 13.1.5): a range of this version only.
    const std::string if_range = req.get_header_value("If-Range");
    if (if_range.empty() || (!etag.empty() && if_range == etag)) {
      const size_t size = r.body.size();
      if (std::optional<Slice> slice = Resolve(*ex->range, size)) {
        r.status = 206;
        r.body = r.body.substr(slice->offset, slice->length);
        r.SetHeader("Content-Range", ContentRange(*slice, size));
        ranged = true;
      } else {
        api::ApiResponse problem = api::Problem(
            416, "the range is outside the " + std::to_string(size) +
                     "-byte entity (one range per request; bytes=FIRST-LAST, "
                     "FIRST- or -SUFFIX)");
        problem.SetHeader("Content-Range", "bytes */" + std::to_string(size));
        r = std::move(problem);
      }
    }
  }
  const bool compressible = IsCompressible(r.content_type);
  const bool gzip = ex && ex->gzip && compressible && !ranged;
  res.status = r.status;
  if (compressible || r.status == 304)
    res.set_header("Vary", "Accept-Encoding");
  if (r.stream) {
    for (auto& [k, v] : r.headers) res.set_header(k, v);
    auto stream = std::move(r.stream);
    if (gzip) res.set_header("Content-Encoding", "gzip");
    // A reverse proxy passes the pieces on as they come (nginx reads this).
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider(
        r.content_type, [stream, gzip](size_t, httplib::DataSink& sink) {
          auto write = [&](std::string_view piece) {
            return sink.write(piece.data(), piece.size());
          };
          bool ok;
          if (gzip) {
            GzipWriter z(write);
            ok = stream(
                     [&](std::string_view piece) { return z.Write(piece); }) &&
                 z.Finish();
          } else {
            ok = stream(write);
          }
          if (ok) sink.done();
          return ok;
        });
    return;
  }
  const bool compress = gzip && r.body.size() >= kMinCompressBytes;
  // A compressed body is another representation: its ETag is weak (as nginx
  // makes it); the router's If-None-Match check finds the tag inside W/"...".
  const bool weaken = !etag.empty() && etag.rfind("W/", 0) != 0 &&
                      (compress || (r.status == 304 && ex && ex->gzip));
  for (auto& [k, v] : r.headers) {
    res.set_header(k, weaken && k == "ETag" ? "W/" + v : v);
  }
  if (r.status == 304 || r.status == 204) return;
  if (compress) {
    res.set_header("Content-Encoding", "gzip");
    res.set_content(GzipBytes(r.body), r.content_type);
  } else {
    res.set_content(std::move(r.body), r.content_type);
  }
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

// cpp-httplib's Server with our connection loop (see server.h).
class HttpServer::Wall : public httplib::Server {
 public:
  Wall(const HttpOptions& o, HttpMetrics* metrics, const LineLog* log)
      : options_(o),
        peers_(o.PerPeerLimit()),
        clients_(o.PerPeerLimit()),
        metrics_(metrics),
        log_(log),
        parker_(o.max_idle_connections,
                std::chrono::seconds(o.keep_alive_timeout_s)) {}

  // httplib 0.11.4 listens with a backlog of 5 (compiled into the library):
  // under load, new connections' SYNs are dropped and retried by clients only
  // after 1 s. Calling listen() again on the bound socket raises the backlog
  // (Linux).
  void RaiseBacklog(int backlog) {
    const socket_t sock = svr_sock_;
    if (sock != INVALID_SOCKET) ::listen(sock, backlog);
  }

  // The worker pool, shared between httplib's accept loop (new connections)
  // and the parker (connections whose next request has come).
  httplib::TaskQueue* NewTaskQueue() {
    pool_ = std::make_shared<BoundedPool>(options_.threads,
                                          options_.queued_connections);
    return new PoolHandle(pool_, &parker_);
  }

  PeerCounter& clients() { return clients_; }
  int per_peer_limit() const { return peers_.limit(); }

 private:
  // One accepted connection, from its first request to its close; parked
  // between requests, served by whichever worker its next request finds.
  struct Connection {
    Connection(int fd, std::string peer_address, bool by_proxy,
               ConnectionStream::Limits limits, std::function<bool()> stopping,
               size_t max_requests)
        : sock(fd),
          peer(std::move(peer_address)),
          proxy(by_proxy),
          strm(fd, limits, std::move(stopping)),
          left(max_requests) {}
    const int sock;
    const std::string peer;
    const bool proxy;
    ConnectionStream strm;
    size_t left;            // requests it may still make
    bool reset = false;     // cut off: drop what the kernel still holds for it
    bool counted = !proxy;  // holds one of its peer's connection slots
  };

  bool stopping() const { return svr_sock_ == INVALID_SOCKET; }

  // Overrides httplib's (a private virtual: overriding needs no access).
  bool process_and_close_socket(socket_t sock) override {
    const std::string peer = PeerAddress(sock);
    const bool proxy =
        !options_.trusted_proxy.empty() && peer == options_.trusted_proxy;
    if (!proxy && !peers_.Acquire(peer)) {
      Refuse(sock, peer);
      ::shutdown(sock, SHUT_RDWR);
      ::close(sock);
      return false;
    }
    Run(std::make_shared<Connection>(
        sock, peer, proxy, StreamLimits(), [this] { return stopping(); },
        keep_alive_max_count_));
    return true;
  }

  ConnectionStream::Limits StreamLimits() {
    ConnectionStream::Limits limits;
    limits.read_timeout = std::chrono::seconds(options_.read_timeout_s);
    limits.write_timeout = std::chrono::seconds(options_.write_timeout_s);
    limits.request_deadline = std::chrono::seconds(options_.request_deadline_s);
    // Room for a request line at httplib's limit (8 KiB) and header fields
    // well past ours, so that the guard can answer 431 with the sizes.
    limits.max_header_section = 8192 + 8 * options_.max_header_bytes;
    limits.min_send_rate = options_.min_send_rate_bytes_s;
    limits.send_window = std::chrono::seconds(options_.send_rate_window_s);
    limits.lagging = &lagging_;
    limits.max_lagging = options_.LaggingLimit();
    return limits;
  }

  // Serves what has arrived, then parks the connection or closes it.
  void Run(std::shared_ptr<Connection> c) {
    if (!ServeReady(*c) || stopping()) {
      Close(*c);
      return;
    }
    parker_.Park(c->sock, [this, c](ConnectionParker::Wake why) {
      if (why == ConnectionParker::Wake::kReadable && pool_ &&
          pool_->Resume([this, c] { Run(c); }))
        return;
      Close(*c);
    });
  }

  void Close(Connection& c) {
    if (c.reset) {
      // A reset, not a FIN behind megabytes the client will never read.
      const linger abort{1, 0};
      ::setsockopt(c.sock, SOL_SOCKET, SO_LINGER, &abort, sizeof abort);
    } else {
      ::shutdown(c.sock, SHUT_RDWR);
    }
    ::close(c.sock);
    if (c.counted) peers_.Release(c.peer);
  }

  // The requests whose bytes are there, one after the other; true when the
  // connection stays open and waits (parked) for its next request.
  bool ServeReady(Connection& c) {
    ConnectionStream& strm = c.strm;
    while (!stopping() && c.left > 0) {
      if (!strm.Ready()) return true;
      // Its turn under the request threads' share of the cores.
      const CpuBudget::Ticket turn =
          budget ? budget->Admit() : CpuBudget::Ticket();
      strm.StartRequest();
      Exchange ex;
      ex.proxied = c.proxy;
      ex.stream = &strm;
      ex.slot_counted = &c.counted;
      ex.peer = &c.peer;
      t_exchange = &ex;
      bool closed = false;
      const bool ret =
          process_request(strm, c.left == 1, closed,
                          [&](httplib::Request& req) { Setup(req, ex); });
      t_exchange = nullptr;
      if (budget) budget->Settle(turn);
      strm.EndRequest();
      if (!ex.counted_client.empty()) clients_.Release(ex.counted_client);
      if (!ret && strm.written() == 0 && !stopping()) {
        // httplib gave up reading the request line without answering.
        if (strm.read_timed_out()) {
          AnswerDeadline(c.sock, strm.deadline_passed());
          return false;
        }
        if (strm.header_overflow()) {
          WriteCanned(c.sock, 431, HeaderOverflowDetail());
          LingeringClose(c.sock, svr_sock_);
          return false;
        }
      }
      if (strm.slow_reader()) {
        c.reset = true;  // its answer is cut short
        return false;
      }
      if (ex.close) {
        LingeringClose(c.sock, svr_sock_);
        return false;
      }
      if (!ret || closed) return false;
      --c.left;
    }
    return false;
  }

  std::string HeaderOverflowDetail() const {
    return "the request's header section is longer than " +
           std::to_string(8192 + 8 * options_.max_header_bytes) +
           " bytes; the limits are " +
           std::to_string(options_.max_header_bytes) + " bytes and " +
           std::to_string(options_.max_headers) + " fields";
  }

  void AnswerDeadline(int fd, bool whole_request) {
    WriteCanned(fd, 408,
                whole_request
                    ? "the request's headers and body did not arrive within " +
                          std::to_string(options_.request_deadline_s) + " s"
                    : "no byte of the request arrived for " +
                          std::to_string(options_.read_timeout_s) + " s");
    metrics_->Observe("deadline", "-", 408,
                      static_cast<double>(options_.request_deadline_s));
    DiscardPending(fd);
  }

  // A connection over the per-peer cap: answered 503 without reading it.
  void Refuse(int fd, const std::string& peer) {
    DiscardPending(fd);
    WriteCanned(fd, 503,
                "this address holds " + std::to_string(peers_.limit()) +
                    " connections already (the limit); retry once one has "
                    "closed",
                {"Retry-After: 1"});
    ::shutdown(fd, SHUT_WR);
    DiscardPending(fd);
    metrics_->Observe("refused", "-", 503, 0.0);
    // One line per second at most, whatever the flood.
    const int64_t now_s = std::chrono::duration_cast<std::chrono::seconds>(
                              Clock::now().time_since_epoch())
                              .count();
    refused_since_log_.fetch_add(1);
    int64_t last = last_refusal_log_s_.load();
    if (now_s > last &&
        last_refusal_log_s_.compare_exchange_strong(last, now_s)) {
      const int64_t n = refused_since_log_.exchange(0);
      (*log_)("http " + (peer.empty() ? std::string("-") : peer) + " refused " +
              std::to_string(n) +
              " connection(s) over the per-address limit of " +
              std::to_string(peers_.limit()));
    }
  }

  // A connection whose answer says Connection: close (its client asked, it
  // reached keep_alive_max_requests, or it was rejected) gives its slot back
  // once that answer is decided and before it is written: the client's next
  // connection comes while the answer is on its way, and was refused
  // otherwise (16 clients making a connection per request got hundreds of
  // 503s a second). Its body has been read; the write is bounded by the
  // write timeout and the slow-reader cut.
 public:
  void AnswerDecided(const httplib::Response& res) {
    Exchange* ex = t_exchange;
    if (!ex || !ex->slot_counted || !*ex->slot_counted) return;
    if (Lower(res.get_header_value("Connection")) != "close") return;
    peers_.Release(*ex->peer);
    *ex->slot_counted = false;
  }

 private:
  // Runs after httplib has parsed the request line and headers.
  void Setup(httplib::Request& req, Exchange& ex) const {
    if (ex.proxied && req.has_header("X-Forwarded-For")) {
      // The last field, as the proxy sets it (nginx: $remote_addr).
      const size_t n = req.get_header_value_count("X-Forwarded-For");
      const std::string client =
          LastForwardedFor(req.get_header_value("X-Forwarded-For", n - 1));
      if (!client.empty()) req.remote_addr = client;
    }
    // At most one range, and only on GET: httplib never sees any.
    if (req.ranges.size() == 1 && req.method == "GET") {
      const auto [first, last] = req.ranges.front();
      if (first >= 0 || last >= 0)
        ex.range =
            ByteRange{static_cast<int64_t>(first), static_cast<int64_t>(last)};
    }
    req.ranges.clear();
    req.params = QueryParams(req.target);
    ex.gzip = AcceptsGzip(JoinedHeader(req, "Accept-Encoding"));
    req.headers.erase("Accept-Encoding");
  }

  const HttpOptions& options_;
  PeerCounter peers_;    // connections per peer address (not the proxy)
  PeerCounter clients_;  // requests in flight per proxied client
  HttpMetrics* metrics_;
  const LineLog* log_;
  std::atomic<int64_t> last_refusal_log_s_{0};
  std::atomic<int64_t> refused_since_log_{0};
  std::atomic<int> lagging_{0};  // answers to clients that read slowly
  ConnectionParker parker_;
  std::shared_ptr<BoundedPool> pool_;  // set before the accept loop starts

 public:
  CpuBudget* budget = nullptr;  // set before the accept loop starts
};

namespace {

// The guard: framing and size limits, before any body byte is read.
httplib::Server::HandlerResponse Guard(const HttpOptions& o,
                                       PeerCounter& clients,
                                       const httplib::Request& req,
                                       httplib::Response& res) {
  Exchange* ex = t_exchange;
  if (ex) {
    ex->started = Clock::now();
    ex->has_started = true;
    ex->route = "guard";
  }
  auto reject = [&](int status, const std::string& detail) {
    SetProblem(res, status, detail);
    res.set_header("Connection", "close");
    if (ex) ex->close = true;  // the body, if any, stays unread
    return httplib::Server::HandlerResponse::Handled;
  };
  size_t header_bytes = 0;
  for (const auto& [k, v] : req.headers)
    header_bytes += k.size() + v.size() + 4;
  if (req.headers.size() > o.max_headers + 4 ||
      header_bytes > o.max_header_bytes) {
    return reject(431, "the request's header section has " +
                           std::to_string(header_bytes) + " bytes in " +
                           std::to_string(req.headers.size()) +
                           " fields; the limits are " +
                           std::to_string(o.max_header_bytes) + " bytes and " +
                           std::to_string(o.max_headers) + " fields");
  }
  // RFC 9112 section 3.2: exactly one Host on an HTTP/1.1 request.
  const size_t hosts = req.get_header_value_count("Host");
  if (hosts > 1) return reject(400, "Host is given more than once");
  if (hosts == 0 && req.version == "HTTP/1.1")
    return reject(400, "an HTTP/1.1 request needs a Host header");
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
  if (lengths > 1) return reject(400, "Content-Length is given more than once");
  if (lengths == 1) {
    const std::string v = req.get_header_value("Content-Length");
    if (v.empty() || v.size() > 18 ||
        !std::all_of(v.begin(), v.end(),
                     [](unsigned char c) { return std::isdigit(c); })) {
      return reject(
          400, "Content-Length '" + v.substr(0, 40) + "' is not a byte count");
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
  // Through the trusted proxy, one client may have as many requests in
  // flight as a direct peer may have connections.
  if (ex && ex->proxied) {
    if (!clients.Acquire(req.remote_addr)) {
      res.set_header("Retry-After", "1");
      return reject(503, "the client " + req.remote_addr + " has " +
                             std::to_string(clients.limit()) +
                             " requests in flight already (the limit)");
    }
    ex->counted_client = req.remote_addr;
  }
  return httplib::Server::HandlerResponse::Unhandled;
}

// httplib's own answers (400 for a bad request line, 413, 414 ...) get the
// envelope too.
httplib::Server::HandlerResponse ErrorAnswer(const HttpOptions& o,
                                             httplib::Response& res) {
  if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
  // httplib's own answer: the request was not read to its end.
  if (Exchange* ex = t_exchange) ex->close = true;
  res.set_header("Connection", "close");
  const ConnectionStream* strm = t_exchange ? t_exchange->stream : nullptr;
  if (strm && strm->deadline_passed()) {
    SetProblem(res, 408,
               "the request's headers and body did not arrive within " +
                   std::to_string(o.request_deadline_s) + " s");
    return httplib::Server::HandlerResponse::Handled;
  }
  if (strm && strm->read_timed_out()) {
    SetProblem(res, 408,
               "no byte of the request arrived for " +
                   std::to_string(o.read_timeout_s) + " s");
    return httplib::Server::HandlerResponse::Handled;
  }
  if (strm && strm->header_overflow()) {
    SetProblem(res, 431,
               "the request's header section is above the size limit "
               "(" +
                   std::to_string(o.max_header_bytes) + " bytes)");
    return httplib::Server::HandlerResponse::Handled;
  }
  SetProblem(res, res.status,
             res.status == 400   ? "the request is not valid HTTP/1.1"
             : res.status == 413 ? "the body is above the size limit"
             : res.status == 414 ? "the request target is too long"
                                 : api::StatusTitle(res.status));
  return httplib::Server::HandlerResponse::Handled;
}

}  // namespace

HttpServer::HttpServer(const api::Router* router, HttpOptions options,
                       HttpMetrics* metrics, LineLog log)
    : router_(router),
      options_(std::move(options)),
      metrics_(metrics),
      log_(std::move(log)),
      server_(std::make_unique<Wall>(options_, metrics_, &log_)) {
  Configure();
}

HttpServer::~HttpServer() {
  // A Stop from another thread (a signal's) may still be running: it ends
  // before the members it uses go.
  std::lock_guard<std::mutex> lock(listen_mu_);
}

// Everything that passed the guard goes to the router.
void HttpServer::Dispatch(const httplib::Request& req,
                          httplib::Response& res) const {
  api::ApiRequest a;
  a.method = req.method;
  a.path = req.path;
  a.remote_addr = req.remote_addr;  // the peer, or whom the proxy names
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
  Exchange* ex = t_exchange;
  if (ex) ex->route = route;
  Deliver(req, std::move(r), ex, res);
}

void HttpServer::AnswerException(const httplib::Request& req,
                                 httplib::Response& res,
                                 std::exception_ptr ep) const {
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
}

// One line per answer (escaped by the log itself), and the metrics.
void HttpServer::LogExchange(const httplib::Request& req,
                             const httplib::Response& res) const {
  const Exchange* ex = t_exchange;
  const bool started = ex && ex->has_started;
  const double seconds =
      started
          ? std::chrono::duration<double>(Clock::now() - ex->started).count()
          : 0.0;
  const std::string route = started ? ex->route : "invalid";
  metrics_->Observe(route, req.method.empty() ? "-" : req.method, res.status,
                    seconds);
  std::string target = RedactTarget(req.target.empty() ? req.path : req.target);
  if (target.size() > 200) target = target.substr(0, 200) + "...";
  char ms[32];
  std::snprintf(ms, sizeof ms, "%.2f", seconds * 1000.0);
  const std::string& peer = req.remote_addr.empty() ? "-" : req.remote_addr;
  log_("http " + peer + " \"" + req.method + " " + target + "\" " +
       std::to_string(res.status) + " " + ms + " ms route=" + route);
}

void HttpServer::Configure() {
  httplib::Server& s = *server_;
  const HttpOptions o = options_;
  Wall* wall = server_.get();
  s.new_task_queue = [wall] { return wall->NewTaskQueue(); };
  s.set_payload_max_length(o.max_body_bytes);
  // Read and write timeouts are applied by ConnectionStream; the keep-alive
  // settings also go into httplib's Keep-Alive answer header.
  s.set_keep_alive_timeout(o.keep_alive_timeout_s);
  s.set_keep_alive_max_count(static_cast<size_t>(o.keep_alive_max_requests));
  s.set_tcp_nodelay(true);
  s.set_pre_routing_handler(
      [o, wall](const httplib::Request& req, httplib::Response& res) {
        return Guard(o, wall->clients(), req, res);
      });
  auto dispatch = [this](const httplib::Request& req, httplib::Response& res) {
    Dispatch(req, res);
  };
  const std::string all = ".*";
  s.Get(all, dispatch);
  s.Post(all, dispatch);
  s.Put(all, dispatch);
  s.Patch(all, dispatch);
  s.Delete(all, dispatch);
  s.Options(all, dispatch);
  s.set_post_routing_handler(
      [wall](const httplib::Request&, httplib::Response& res) {
        wall->AnswerDecided(res);
      });
  s.set_error_handler(httplib::Server::HandlerWithResponse(
      [o](const httplib::Request&, httplib::Response& res) {
        return ErrorAnswer(o, res);
      }));
  s.set_exception_handler(
      [this](const httplib::Request& req, httplib::Response& res,
             std::exception_ptr ep) { AnswerException(req, res, ep); });
  s.set_logger([this](const httplib::Request& req,
                      const httplib::Response& res) { LogExchange(req, res); });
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
  {
    std::lock_guard<std::mutex> lock(listen_mu_);
    if (stopped_) return;
    server_->RaiseBacklog(options_.listen_backlog);
  }
  server_->listen_after_bind();
}

void HttpServer::ShareCores(std::function<bool()> contended) {
  budget_ = std::make_unique<CpuBudget>(
      options_.request_cpu_cores,
      std::chrono::milliseconds(options_.request_cpu_burst_ms),
      std::move(contended), log_);
  server_->budget = budget_.get();
}

void HttpServer::Stop() {
  std::lock_guard<std::mutex> lock(listen_mu_);
  if (budget_) budget_->Stop();
  stopped_ = true;
  server_->stop();
}

}  // namespace platoonlab::http
