#include "http/connection_stream.h"

#include <linux/sockios.h>
#include <netdb.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "http/peers.h"

namespace platoonlab::http {
namespace {

constexpr std::chrono::milliseconds kSlice{100};
// How long a full socket buffer may wait before its answer counts as lagging.
constexpr std::chrono::milliseconds kLagAfter{200};

void AddressOf(bool peer, int fd, std::string& ip, int& port) {
  sockaddr_storage ss{};
  socklen_t len = sizeof ss;
  auto* sa = reinterpret_cast<sockaddr*>(&ss);
  const int rc = peer ? getpeername(fd, sa, &len) : getsockname(fd, sa, &len);
  char host[NI_MAXHOST], serv[NI_MAXSERV];
  if (rc != 0 || getnameinfo(sa, len, host, sizeof host, serv, sizeof serv,
                             NI_NUMERICHOST | NI_NUMERICSERV) != 0) {
    ip.clear();
    port = -1;
    return;
  }
  const std::string canonical = CanonicalAddress(host);
  ip = canonical.empty() ? host : canonical;
  port = std::atoi(serv);
}

}  // namespace

ConnectionStream::ConnectionStream(int fd, Limits limits,
                                   std::function<bool()> stopping)
    : fd_(fd), limits_(limits), stopping_(std::move(stopping)) {
  StartRequest();
}

ConnectionStream::~ConnectionStream() { StopLagging(); }

bool ConnectionStream::StartLagging() {
  if (lagging_) return true;
  if (limits_.lagging) {
    if (limits_.lagging->fetch_add(1) >= limits_.max_lagging) {
      limits_.lagging->fetch_sub(1);
      return false;
    }
  }
  lagging_ = true;
  window_end_ = Clock::now() + limits_.send_window;
  window_start_bytes_ = Delivered();
  return true;
}

size_t ConnectionStream::Delivered() const {
  int queued = 0;  // sent but not yet acknowledged by the client
  if (::ioctl(fd_, SIOCOUTQ, &queued) != 0 || queued < 0 ||
      static_cast<size_t>(queued) > sent_total_)
    return sent_total_;
  return sent_total_ - static_cast<size_t>(queued);
}

void ConnectionStream::StopLagging() {
  if (!lagging_) return;
  lagging_ = false;
  if (limits_.lagging) limits_.lagging->fetch_sub(1);
}

bool ConnectionStream::Ready() const {
  if (buf_begin_ < buf_end_) return true;
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, 0) > 0;
}

void ConnectionStream::StartRequest() {
  StopLagging();
  slow_reader_ = false;
  deadline_ = Clock::now() + limits_.request_deadline;
  in_headers_ = true;
  header_bytes_ = line_bytes_ = lines_ = 0;
  prev_ = 0;
  deadline_passed_ = read_timed_out_ = header_overflow_ = false;
  written_ = 0;
}

ConnectionStream::Wait ConnectionStream::WaitFor(
    short events, Clock::time_point until) const {
  for (;;) {
    if (stopping_ && stopping_()) return Wait::kStopping;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        until - Clock::now());
    if (left.count() <= 0) return Wait::kTimeout;
    pollfd p{fd_, events, 0};
    const int r =
        ::poll(&p, 1, static_cast<int>(std::min(left, kSlice).count()));
    if (r < 0) {
      if (errno == EINTR) continue;
      return Wait::kError;
    }
    if (r == 0) continue;
    if (p.revents & events) return Wait::kReady;
    // Hang-up with nothing to read: recv() reports the end of the stream.
    if ((events & POLLIN) && (p.revents & POLLHUP)) return Wait::kReady;
    return Wait::kError;
  }
}

bool ConnectionStream::WaitForRequest(std::chrono::milliseconds idle) {
  if (buf_begin_ < buf_end_) return true;
  return WaitFor(POLLIN, Clock::now() + idle) == Wait::kReady;
}

bool ConnectionStream::Account(const char* p, size_t n) {
  for (size_t i = 0; i < n && in_headers_; ++i) {
    if (++header_bytes_ > limits_.max_header_section) {
      header_overflow_ = true;
      return false;
    }
    ++line_bytes_;
    if (p[i] == '\n') {
      // httplib ends the header section at a line that is exactly CRLF.
      if (lines_ > 0 && line_bytes_ == 2 && prev_ == '\r') in_headers_ = false;
      ++lines_;
      line_bytes_ = 0;
    }
    prev_ = p[i];
  }
  return true;
}

ssize_t ConnectionStream::read(char* ptr, size_t size) {
  if (size == 0) return 0;
  if (buf_begin_ == buf_end_) {
    const auto until = std::min(Clock::now() + limits_.read_timeout, deadline_);
    const Wait w = WaitFor(POLLIN, until);
    if (w != Wait::kReady) {
      if (w == Wait::kTimeout) {
        read_timed_out_ = true;
        deadline_passed_ = Clock::now() >= deadline_;
      }
      return -1;
    }
    ssize_t n;
    do {
      n = ::recv(fd_, buf_, sizeof buf_, MSG_DONTWAIT);
    } while (n < 0 && (errno == EINTR || errno == EAGAIN));
    if (n <= 0) return n;
    buf_begin_ = 0;
    buf_end_ = static_cast<size_t>(n);
  }
  const size_t n = std::min(size, buf_end_ - buf_begin_);
  const char* from = buf_ + buf_begin_;
  if (!Account(from, n)) return -1;
  std::memcpy(ptr, from, n);
  buf_begin_ += n;
  return static_cast<ssize_t>(n);
}

ssize_t ConnectionStream::write(const char* ptr, size_t size) {
  for (;;) {
    if (lagging_ && Clock::now() >= window_end_) {
      const double window_s =
          std::chrono::duration<double>(limits_.send_window).count();
      const size_t delivered = Delivered();
      if (static_cast<double>(delivered - window_start_bytes_) <
          static_cast<double>(limits_.min_send_rate) * window_s) {
        slow_reader_ = true;
        return -1;
      }
      window_end_ = Clock::now() + limits_.send_window;
      window_start_bytes_ = delivered;
    }
    // Non-blocking: a blocking send() of a large answer to a client that
    // reads slowly would wait without any timeout.
    const ssize_t n = ::send(fd_, ptr, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      written_ += static_cast<size_t>(n);
      sent_total_ += static_cast<size_t>(n);
      return n;
    }
    if (n == 0 || (errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK))
      return -1;
    if (errno == EINTR) continue;
    if (!lagging_) {
      // The socket's buffer is full. A client that reads on empties it at
      // once; one that has not within kLagAfter lags and needs a place.
      const Wait w = WaitFor(POLLOUT, Clock::now() + kLagAfter);
      if (w == Wait::kReady) continue;
      if (w != Wait::kTimeout) return -1;
      if (!StartLagging()) {
        slow_reader_ = true;
        return -1;
      }
      continue;
    }
    const auto until =
        std::min(Clock::now() + limits_.write_timeout, window_end_);
    const Wait w = WaitFor(POLLOUT, until);
    if (w == Wait::kReady) continue;
    if (w != Wait::kTimeout || Clock::now() < window_end_) return -1;
  }
}

bool ConnectionStream::is_readable() const {
  return buf_begin_ < buf_end_ ||
         WaitFor(POLLIN, Clock::now() + limits_.read_timeout) == Wait::kReady;
}

// httplib asks before each piece of a chunked answer; the waiting (bounded by
// the rate floor) happens in write().
bool ConnectionStream::is_writable() const {
  if (slow_reader_) return false;
  pollfd p{fd_, POLLOUT, 0};
  return ::poll(&p, 1, 0) >= 0 && !(p.revents & (POLLERR | POLLHUP | POLLNVAL));
}

void ConnectionStream::get_remote_ip_and_port(std::string& ip,
                                              int& port) const {
  AddressOf(true, fd_, ip, port);
}

void ConnectionStream::get_local_ip_and_port(std::string& ip, int& port) const {
  AddressOf(false, fd_, ip, port);
}

}  // namespace platoonlab::http
