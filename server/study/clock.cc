#include "study/clock.h"

#include <ctime>

namespace platoonlab::study {
namespace {

std::string Rfc3339(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

std::string NowUtc() { return Rfc3339(std::time(nullptr)); }

std::string UtcSecondsAgo(double seconds) {
  return Rfc3339(std::time(nullptr) - static_cast<std::time_t>(seconds));
}

std::chrono::nanoseconds ThreadCpuTime() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

}  // namespace platoonlab::study
