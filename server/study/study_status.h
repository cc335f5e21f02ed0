// The lifecycle of a study: accepted -> running -> successful | failed, and
// dismissed (cancelled) from accepted or running. The status words are part
// of the API (`status` of a study, `?status=` of the list): Name() is the one
// place that spells them.
#ifndef PLATOONLAB_STUDY_STUDY_STATUS_H_
#define PLATOONLAB_STUDY_STUDY_STATUS_H_

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace platoonlab::study {

enum class StudyStatus {
  kAccepted,
  kRunning,
  kSuccessful,
  kFailed,
  kDismissed
};

inline constexpr std::array<StudyStatus, 5> kAllStudyStatuses = {
    StudyStatus::kAccepted, StudyStatus::kRunning, StudyStatus::kSuccessful,
    StudyStatus::kFailed, StudyStatus::kDismissed};

// "accepted", "running", "successful", "failed", "dismissed".
const char* Name(StudyStatus status);
std::optional<StudyStatus> ParseStudyStatus(std::string_view name);
// "accepted, running, successful, failed, dismissed" (for error messages).
std::string StudyStatusList();

// Accepted or running: the study still has work to do (it counts against the
// owner's active quota and is resumed at start-up).
inline bool IsActive(StudyStatus status) {
  return status == StudyStatus::kAccepted || status == StudyStatus::kRunning;
}

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_STUDY_STATUS_H_
