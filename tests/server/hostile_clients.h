// Hostile clients for the HTTP layer's tests, over plain TCP (the embedded
// server) or TLS (the same cases through nginx): raw exchanges from a chosen
// loopback source address, connections that trickle header bytes, and
// latency probes.
#ifndef PLATOONLAB_TESTS_SERVER_HOSTILE_CLIENTS_H_
#define PLATOONLAB_TESTS_SERVER_HOSTILE_CLIENTS_H_

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "server_process.h"

namespace platoonlab::testing {

struct Target {
  int port = 0;
  bool tls = false;  // TLS with ALPN "http/1.1" (no certificate check)
};

// One client connection to 127.0.0.1 from `source` (another loopback
// address, e.g. 127.0.0.2, for a second client).
class ClientConn {
 public:
  // `receive_buffer` > 0: SO_RCVBUF before connecting (a tiny window).
  static std::unique_ptr<ClientConn> Open(const Target& target,
                                          const std::string& source,
                                          const std::string& alpn = "",
                                          int receive_buffer = 0);
  ~ClientConn();
  ClientConn(const ClientConn&) = delete;
  ClientConn& operator=(const ClientConn&) = delete;

  // Writes all of `data` (false: the peer has closed or reset).
  bool Send(const std::string& data);
  // Reads what arrives within `wait`; appends to `out`. Returns false once the
  // peer has closed the connection (or reset it).
  bool Receive(std::string* out, std::chrono::milliseconds wait);
  // The ALPN protocol the TLS server chose ("" without TLS).
  std::string Alpn() const;
  int fd() const { return fd_; }

 private:
  ClientConn() = default;
  int fd_ = -1;
  struct Tls;
  std::unique_ptr<Tls> tls_;
};

// Sends `request` and reads until the server closes the connection, `timeout`
// passes or (with `first_only`) one whole response has arrived.
std::string Exchange(const Target& target, const std::string& request,
                     std::chrono::milliseconds timeout, bool* closed = nullptr,
                     bool first_only = true,
                     const std::string& source = "127.0.0.1");

// `count` connections from `source` that each send a request's header one
// byte every `interval`, on one thread, until Stop() (or the server closes
// them).
class Tricklers {
 public:
  Tricklers(const Target& target, const std::string& source, int count,
            std::chrono::milliseconds interval);
  ~Tricklers();
  int opened() const { return static_cast<int>(conns_.size()); }
  // When the last connection was open.
  std::chrono::steady_clock::time_point all_open() const { return start_; }
  // Connections the server has closed so far, and when (seconds after that
  // connection was opened), with what they received.
  struct Closed {
    double after_s;
    std::string received;
  };
  std::vector<Closed> Stop();

 private:
  void Run();
  std::vector<std::unique_ptr<ClientConn>> conns_;
  std::vector<std::string> received_;
  std::vector<double> closed_at_;  // < 0: still open
  std::vector<std::chrono::steady_clock::time_point> opened_at_;
  std::chrono::milliseconds interval_;
  std::chrono::steady_clock::time_point start_;
  struct Worker;
  std::unique_ptr<Worker> worker_;
};

// `count` keep-alive connections, spread over `sources`, that each ask for
// /healthz every `interval` and read the answers, on one thread, until
// Stop(): connections that mostly wait for their next request.
class KeepAlivers {
 public:
  KeepAlivers(const Target& target, const std::vector<std::string>& sources,
              int count, std::chrono::milliseconds interval);
  ~KeepAlivers();
  int opened() const { return static_cast<int>(conns_.size()); }
  // Stops; how many answers arrived, and how many connections the server
  // closed.
  struct Counts {
    int answers = 0;
    int closed = 0;
  };
  Counts Stop();

 private:
  void Run();
  std::vector<std::unique_ptr<ClientConn>> conns_;
  std::vector<std::string> received_;
  std::vector<bool> closed_;
  std::chrono::milliseconds interval_;
  struct Worker;
  std::unique_ptr<Worker> worker_;
};

// `count` connections, spread over `sources`, with a receive buffer of 4 KiB,
// that each ask for `path` and never read a byte of the answer.
std::vector<std::unique_ptr<ClientConn>> NonReaders(
    const Target& target, const std::vector<std::string>& sources, int count,
    const std::string& path);

// "127.0.<third>.1" ... "127.0.<third>.<count>".
std::vector<std::string> LoopbackAddresses(int third, int count);

struct ProbeStats {
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  int failed = 0;  // no 200 within 5 s
};

// The bound on a probe's p99 beside held connections [ms]. What it catches is
// a held connection that holds a thread: a probe then waits for a thread
// until a lagging reader is cut (the rate floor's 2 s window) or a write times
// out (5 s). In release the bound is 1 s. Under ThreadSanitizer the server
// runs 5-15x slower and one probe in 40 has been seen at 1.08 s while p50 was
// 1.5 ms, so there the bound is the 2 s window itself, which a held thread
// still exceeds.
inline constexpr double kProbeP99BoundMs = kThreadSanitizer ? 2000.0 : 1000.0;

// `count` GET `path` requests from `source`, one after the other, each on a
// new connection (connect, TLS handshake and answer timed together).
ProbeStats Probe(const Target& target, const std::string& source, int count,
                 std::chrono::milliseconds spacing,
                 const std::string& path = "/healthz");

// A free TCP port on 127.0.0.1 (bound and released).
int FreePort();

}  // namespace platoonlab::testing

#endif  // PLATOONLAB_TESTS_SERVER_HOSTILE_CLIENTS_H_
