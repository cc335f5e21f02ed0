// The service's wall clock: every stored timestamp comes from here.
#ifndef PLATOONLAB_STUDY_CLOCK_H_
#define PLATOONLAB_STUDY_CLOCK_H_

#include <string>

namespace platoonlab::study {

// Current UTC time, RFC 3339 with seconds ("2026-12-14T23:59:59Z").
std::string NowUtc();

// The UTC time `seconds` before now, in the same form (a retention cutoff).
std::string UtcSecondsAgo(double seconds);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_CLOCK_H_
