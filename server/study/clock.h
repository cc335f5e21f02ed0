// The service's wall clock: every stored timestamp comes from here; and a
// thread's CPU clock.
#ifndef PLATOONLAB_STUDY_CLOCK_H_
#define PLATOONLAB_STUDY_CLOCK_H_

#include <chrono>
#include <string>

namespace platoonlab::study {

// Current UTC time, RFC 3339 with seconds ("2026-12-14T23:59:59Z").
std::string NowUtc();

// The UTC time `seconds` before now, in the same form (a retention cutoff).
std::string UtcSecondsAgo(double seconds);

// The calling thread's CPU time, user and system (CLOCK_THREAD_CPUTIME_ID):
// what a piece of work cost, whatever else the machine runs.
std::chrono::nanoseconds ThreadCpuTime();

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_CLOCK_H_
