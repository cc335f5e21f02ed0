// The request threads' share of the cores while other work of this process
// wants them (the local simulation workers). Without a bound, clients polling
// flat out take every core they are given: the pool's threads, their clients
// and the kernel's loopback outrun two workers at any nice value. With it,
// requests are admitted in arrival order and spaced so that the CPU time they
// measure on their threads (user and system) stays at `cores` cores on
// average; a burst of `burst` of CPU time passes at once, so a dashboard's
// page load or a client's occasional poll never waits. When the other work is
// idle (or runs elsewhere, e.g. on Slurm) requests are not spaced at all.
// No request waits more than kMaxWait for its turn: a single heavy one (a big
// CSV) is charged its cost but leaves at most that much debt, so it cannot
// stall every dashboard for seconds.
#ifndef PLATOONLAB_HTTP_CPU_BUDGET_H_
#define PLATOONLAB_HTTP_CPU_BUDGET_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

namespace platoonlab::http {

class CpuBudget {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::milliseconds kMaxWait{500};
  // cores <= 0: no bound (Admit never waits). `contended` says whether the
  // other work is running now; it is called once per request.
  // `log` gets a line at most once a minute while requests wait.
  CpuBudget(double cores, Clock::duration burst,
            std::function<bool()> contended,
            std::function<void(const std::string&)> log);

  // A request's turn: taken before it is served, given back with its cost.
  struct Ticket {
    bool charged = false;                  // admitted under the bound
    double estimate = 0.0;                 // [s] of CPU reserved for it
    std::chrono::nanoseconds cpu_start{};  // the thread's CPU clock then
  };
  // Waits until the request may start (at once if unbounded or uncontended,
  // or once Stop was called).
  Ticket Admit();
  // Settles the reservation with the CPU time the request took.
  void Settle(const Ticket& t);
  // Ends every wait (the server is stopping).
  void Stop();

  // Requests that waited for their turn, and the time they waited in total.
  int64_t waited() const;
  double waited_seconds() const;

 private:
  const double cores_;
  const Clock::duration burst_;
  const std::function<bool()> contended_;
  const std::function<void(const std::string&)> log_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  // When the CPU spent and reserved so far is paid back at `cores_`: a time
  // in the past is credit (at most `burst_` of it).
  Clock::time_point paid_until_{};  // mu_
  double estimate_ = 100e-6;        // mu_ [s] running mean of a request's cost
  bool stopped_ = false;            // mu_
  int64_t waited_ = 0;              // mu_
  double waited_seconds_ = 0.0;     // mu_
  // Waits since the last log line, and when that was.
  int64_t logged_waited_ = 0;         // mu_
  double logged_waited_seconds_ = 0;  // mu_
  Clock::time_point last_log_{};      // mu_
};

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_CPU_BUDGET_H_
