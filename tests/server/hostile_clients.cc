#include "hostile_clients.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <mutex>
#include <thread>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

SSL_CTX* TlsContext() {
  static SSL_CTX* ctx = [] {
    SSL_CTX* c = SSL_CTX_new(TLS_client_method());
    SSL_CTX_set_verify(c, SSL_VERIFY_NONE, nullptr);  // a throwaway cert
    return c;
  }();
  return ctx;
}

}  // namespace

struct ClientConn::Tls {
  SSL* ssl = nullptr;
  ~Tls() {
    if (ssl) SSL_free(ssl);
  }
};

std::unique_ptr<ClientConn> ClientConn::Open(const Target& target,
                                             const std::string& source,
                                             const std::string& alpn,
                                             int receive_buffer) {
  std::unique_ptr<ClientConn> c(new ClientConn());
  c->fd_ = socket(AF_INET, SOCK_STREAM, 0);
  if (c->fd_ < 0) return nullptr;
  if (receive_buffer > 0) {
    setsockopt(c->fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer,
               sizeof receive_buffer);
  }
  const int one = 1;
  setsockopt(c->fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  timeval tv{3, 0};
  setsockopt(c->fd_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  timeval rtv{0, 200000};  // a TLS record cut in two never blocks for long
  setsockopt(c->fd_, SOL_SOCKET, SO_RCVTIMEO, &rtv, sizeof rtv);
  sockaddr_in from{};
  from.sin_family = AF_INET;
  inet_pton(AF_INET, source.c_str(), &from.sin_addr);
  if (bind(c->fd_, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0)
    return nullptr;
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(target.port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(c->fd_, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0)
    return nullptr;
  if (target.tls) {
    c->tls_ = std::make_unique<Tls>();
    c->tls_->ssl = SSL_new(TlsContext());
    SSL_set_fd(c->tls_->ssl, c->fd_);
    SSL_set_tlsext_host_name(c->tls_->ssl, "localhost");
    const std::string proto = alpn.empty() ? "http/1.1" : alpn;
    std::string wire(1, static_cast<char>(proto.size()));
    wire += proto;
    SSL_set_alpn_protos(c->tls_->ssl,
                        reinterpret_cast<const unsigned char*>(wire.data()),
                        static_cast<unsigned>(wire.size()));
    timeval hs{5, 0};  // the handshake may wait for a busy server
    setsockopt(c->fd_, SOL_SOCKET, SO_RCVTIMEO, &hs, sizeof hs);
    if (SSL_connect(c->tls_->ssl) != 1) return nullptr;
    setsockopt(c->fd_, SOL_SOCKET, SO_RCVTIMEO, &rtv, sizeof rtv);
  }
  return c;
}

ClientConn::~ClientConn() {
  tls_.reset();
  if (fd_ >= 0) close(fd_);
}

std::string ClientConn::Alpn() const {
  if (!tls_) return "";
  const unsigned char* p = nullptr;
  unsigned n = 0;
  SSL_get0_alpn_selected(tls_->ssl, &p, &n);
  return std::string(reinterpret_cast<const char*>(p), n);
}

bool ClientConn::Send(const std::string& data) {
  size_t sent = 0;
  while (sent < data.size()) {
    const int chunk =
        static_cast<int>(std::min<size_t>(data.size() - sent, size_t{1} << 20));
    ssize_t n;
    if (tls_) {
      n = SSL_write(tls_->ssl, data.data() + sent, chunk);
    } else {
      n = send(fd_, data.data() + sent, static_cast<size_t>(chunk),
               MSG_NOSIGNAL);
    }
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

bool ClientConn::Receive(std::string* out, milliseconds wait) {
  const auto until = Clock::now() + wait;
  char buf[65536];
  for (;;) {
    const bool pending = tls_ && SSL_pending(tls_->ssl) > 0;
    if (!pending) {
      const auto left =
          std::chrono::duration_cast<milliseconds>(until - Clock::now());
      pollfd p{fd_, POLLIN, 0};
      const int r =
          poll(&p, 1, std::max<int>(0, static_cast<int>(left.count())));
      if (r == 0) return true;
      if (r < 0) return errno == EINTR;
    }
    ssize_t n;
    if (tls_) {
      n = SSL_read(tls_->ssl, buf, sizeof buf);
      if (n <= 0) {
        const int e = SSL_get_error(tls_->ssl, static_cast<int>(n));
        if (e == SSL_ERROR_WANT_READ || e == SSL_ERROR_WANT_WRITE) {
          if (Clock::now() >= until) return true;
          continue;
        }
        ERR_clear_error();
        return false;
      }
    } else {
      n = recv(fd_, buf, sizeof buf, 0);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
        if (Clock::now() >= until) return true;
        continue;
      }
      if (n <= 0) return false;
    }
    out->append(buf, static_cast<size_t>(n));
    if (Clock::now() >= until) return true;
  }
}

std::string Exchange(const Target& target, const std::string& request,
                     milliseconds timeout, bool* closed, bool first_only,
                     const std::string& source) {
  if (closed) *closed = false;
  std::unique_ptr<ClientConn> c = ClientConn::Open(target, source);
  if (!c) return "";
  c->Send(request);  // a server that answers early may stop reading
  std::string out;
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    if (!c->Receive(&out, milliseconds(20))) {
      if (closed) *closed = true;
      break;
    }
    if (first_only && CompleteResponse(out)) break;
  }
  return out;
}

struct Tricklers::Worker {
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::thread thread;
};

Tricklers::Tricklers(const Target& target, const std::string& source, int count,
                     milliseconds interval)
    : interval_(interval), worker_(std::make_unique<Worker>()) {
  for (int i = 0; i < count; ++i) {
    std::unique_ptr<ClientConn> c = ClientConn::Open(target, source);
    if (!c) continue;
    c->Send("GET /healthz HTTP/1.1\r\n");
    conns_.push_back(std::move(c));
    opened_at_.push_back(Clock::now());
  }
  received_.resize(conns_.size());
  closed_at_.assign(conns_.size(), -1.0);
  start_ = Clock::now();
  worker_->thread = std::thread([this] { Run(); });
}

Tricklers::~Tricklers() { Stop(); }

void Tricklers::Run() {
  // Header lines that never end the section: "X-a: b\r\n" forever.
  const std::string pattern = "X-a: b\r\n";
  size_t at = 0;
  while (!worker_->stop) {
    const auto next = Clock::now() + interval_;
    {
      std::lock_guard<std::mutex> lock(worker_->mu);
      const std::string byte(1, pattern[at++ % pattern.size()]);
      for (size_t i = 0; i < conns_.size(); ++i) {
        if (closed_at_[i] >= 0) continue;
        conns_[i]->Send(byte);
        if (!conns_[i]->Receive(&received_[i], milliseconds(0))) {
          closed_at_[i] =
              std::chrono::duration<double>(Clock::now() - opened_at_[i])
                  .count();
        }
      }
    }
    // Watch for closes between the bytes too, every 50 ms.
    while (!worker_->stop && Clock::now() < next) {
      std::this_thread::sleep_for(milliseconds(50));
      std::lock_guard<std::mutex> lock(worker_->mu);
      for (size_t i = 0; i < conns_.size(); ++i) {
        if (closed_at_[i] >= 0) continue;
        if (!conns_[i]->Receive(&received_[i], milliseconds(0)))
          closed_at_[i] =
              std::chrono::duration<double>(Clock::now() - opened_at_[i])
                  .count();
      }
    }
  }
}

std::vector<Tricklers::Closed> Tricklers::Stop() {
  worker_->stop = true;
  if (worker_->thread.joinable()) worker_->thread.join();
  std::vector<Closed> out;
  for (size_t i = 0; i < conns_.size(); ++i) {
    if (closed_at_[i] >= 0) out.push_back({closed_at_[i], received_[i]});
  }
  conns_.clear();
  return out;
}

struct KeepAlivers::Worker {
  std::atomic<bool> stop{false};
  std::thread thread;
};

KeepAlivers::KeepAlivers(const Target& target,
                         const std::vector<std::string>& sources, int count,
                         milliseconds interval)
    : interval_(interval), worker_(std::make_unique<Worker>()) {
  for (int i = 0; i < count && !sources.empty(); ++i) {
    std::unique_ptr<ClientConn> c =
        ClientConn::Open(target, sources[i % sources.size()]);
    if (c) conns_.push_back(std::move(c));
  }
  received_.resize(conns_.size());
  closed_.assign(conns_.size(), false);
  worker_->thread = std::thread([this] { Run(); });
}

KeepAlivers::~KeepAlivers() { Stop(); }

void KeepAlivers::Run() {
  const std::string req = "GET /healthz HTTP/1.1\r\nHost: localhost\r\n\r\n";
  while (!worker_->stop) {
    const auto next = Clock::now() + interval_;
    for (size_t i = 0; i < conns_.size() && !worker_->stop; ++i) {
      if (!closed_[i] && !conns_[i]->Send(req)) closed_[i] = true;
    }
    while (!worker_->stop && Clock::now() < next) {
      for (size_t i = 0; i < conns_.size(); ++i) {
        if (!closed_[i] && !conns_[i]->Receive(&received_[i], milliseconds(0)))
          closed_[i] = true;
      }
      std::this_thread::sleep_for(milliseconds(20));
    }
  }
}

KeepAlivers::Counts KeepAlivers::Stop() {
  worker_->stop = true;
  if (worker_->thread.joinable()) worker_->thread.join();
  Counts n;
  for (size_t i = 0; i < received_.size(); ++i) {
    for (size_t at = received_[i].find("HTTP/1.1 200"); at != std::string::npos;
         at = received_[i].find("HTTP/1.1 200", at + 1))
      ++n.answers;
    if (closed_[i]) ++n.closed;
  }
  conns_.clear();
  return n;
}

std::vector<std::unique_ptr<ClientConn>> NonReaders(
    const Target& target, const std::vector<std::string>& sources, int count,
    const std::string& path) {
  std::vector<std::unique_ptr<ClientConn>> out;
  const std::string req =
      "GET " + path + " HTTP/1.1\r\nHost: localhost\r\n\r\n";
  for (int i = 0; i < count && !sources.empty(); ++i) {
    std::unique_ptr<ClientConn> c =
        ClientConn::Open(target, sources[i % sources.size()], "", 4096);
    if (c && c->Send(req)) out.push_back(std::move(c));
  }
  return out;
}

std::vector<std::string> LoopbackAddresses(int third, int count) {
  std::vector<std::string> out;
  for (int i = 1; i <= count; ++i)
    out.push_back("127.0." + std::to_string(third) + "." + std::to_string(i));
  return out;
}

ProbeStats Probe(const Target& target, const std::string& source, int count,
                 milliseconds spacing, const std::string& path) {
  std::vector<double> ms;
  ProbeStats st;
  const std::string req = "GET " + path +
                          " HTTP/1.1\r\nHost: localhost\r\nConnection: "
                          "close\r\n\r\n";
  for (int i = 0; i < count; ++i) {
    const auto t0 = Clock::now();
    const std::string out =
        Exchange(target, req, milliseconds(5000), nullptr, true, source);
    const double took =
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (RawStatus(out) != 200) ++st.failed;
    ms.push_back(took);
    std::this_thread::sleep_for(spacing);
  }
  std::sort(ms.begin(), ms.end());
  if (ms.empty()) return st;
  st.p50_ms = ms[ms.size() / 2];
  st.p99_ms = ms[static_cast<size_t>(std::ceil(0.99 * ms.size())) - 1];
  st.max_ms = ms.back();
  return st;
}

int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

}  // namespace platoonlab::testing
