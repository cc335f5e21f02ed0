// One accepted connection as cpp-httplib's Stream, with the bounds httplib
// 0.11.4 lacks: its own SocketStream times out each recv() on its own (a
// client trickling a header byte every 2 s holds a thread for ever) and lets
// a header line grow without bound. This stream gives every request a
// deadline for its headers and body together, caps the bytes before the
// header section's blank line, and gives up any wait within 100 ms of the
// server stopping, so SIGTERM is not held up by slow clients. It lives as
// long as the connection, so pipelined bytes stay buffered between requests.
// A client that leaves the socket's buffer full for 200 ms reads slower than
// the server writes: its answer is lagging and takes one of a fixed number of
// places (none left: the write fails at once), and once lagging it must take
// at least min_send_rate bytes/s over each send_window (bytes the client
// acknowledged, not bytes the kernel buffered for it) or the write fails,
// whatever the per-send timeout.
#ifndef PLATOONLAB_HTTP_CONNECTION_STREAM_H_
#define PLATOONLAB_HTTP_CONNECTION_STREAM_H_

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <string>

namespace platoonlab::http {

class ConnectionStream : public httplib::Stream {
 public:
  using Clock = std::chrono::steady_clock;
  struct Limits {
    std::chrono::milliseconds read_timeout{5000};   // a wait for any byte
    std::chrono::milliseconds write_timeout{5000};  // a wait to send
    std::chrono::milliseconds request_deadline{
        10000};  // from a request's first byte to the end of its body
    size_t max_header_section =
        136 << 10;  // [bytes] request line and header fields read before the
                    // blank line; beyond: the read fails (400)
    size_t min_send_rate = 16 << 10;              // [bytes/s] while lagging
    std::chrono::milliseconds send_window{2000};  // what the rate is taken over
    std::atomic<int>* lagging = nullptr;  // lagging answers now (shared)
    int max_lagging = 0;                  // places for lagging answers
  };

  ConnectionStream(int fd, Limits limits, std::function<bool()> stopping);
  ~ConnectionStream() override;
  ConnectionStream(const ConnectionStream&) = delete;
  ConnectionStream& operator=(const ConnectionStream&) = delete;

  // A request's bytes are there now (buffered, or readable without waiting;
  // also the end of the stream, which the next read reports).
  bool Ready() const;

  // Waits up to `idle` for the next request's first byte; false when none
  // came, the client closed or the server is stopping.
  bool WaitForRequest(std::chrono::milliseconds idle);
  // A request starts: its deadline runs from now.
  void StartRequest();
  // Its answer is written: a lagging place it held is free again.
  void EndRequest() { StopLagging(); }
  // Why the current request's last read failed.
  bool deadline_passed() const { return deadline_passed_; }
  bool read_timed_out() const { return read_timed_out_; }  // or the deadline
  bool header_overflow() const { return header_overflow_; }
  // Bytes written since StartRequest (0: no answer has begun).
  size_t written() const { return written_; }
  // The current answer's client read below the floor, or found no lagging
  // place: the write failed and the connection is to close.
  bool slow_reader() const { return slow_reader_; }

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return fd_; }

 private:
  enum class Wait { kReady, kTimeout, kStopping, kError };
  // poll() in slices of at most 100 ms until `until`, watching `stopping_`.
  Wait WaitFor(short events, Clock::time_point until) const;
  // Accounts for `n` bytes handed to httplib; false when they pass the
  // header section's cap.
  bool Account(const char* p, size_t n);
  // A write would block: the answer becomes lagging (false: no place).
  bool StartLagging();
  void StopLagging();
  // Bytes the client has acknowledged over the connection's life: what it
  // has taken, not what the kernel holds for it.
  size_t Delivered() const;

  const int fd_;
  const Limits limits_;
  const std::function<bool()> stopping_;

  char buf_[16384];
  size_t buf_begin_ = 0, buf_end_ = 0;

  Clock::time_point deadline_;
  bool in_headers_ = true;  // before the blank line ending the header section
  size_t header_bytes_ = 0;
  size_t line_bytes_ = 0;  // bytes of the current line so far
  size_t lines_ = 0;       // lines completed in this request
  char prev_ = 0;          // the byte handed out before
  bool deadline_passed_ = false;
  bool read_timed_out_ = false;
  bool header_overflow_ = false;
  size_t written_ = 0;
  bool lagging_ = false;           // holds one of limits_.lagging's places
  Clock::time_point window_end_;   // while lagging: when the rate is checked
  size_t window_start_bytes_ = 0;  // Delivered() when the window began
  size_t sent_total_ = 0;          // bytes sent on this connection
  bool slow_reader_ = false;
};

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_CONNECTION_STREAM_H_
