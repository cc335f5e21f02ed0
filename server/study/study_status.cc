#include "study/study_status.h"

namespace platoonlab::study {

const char* Name(StudyStatus status) {
  switch (status) {
    case StudyStatus::kAccepted:
      return "accepted";
    case StudyStatus::kRunning:
      return "running";
    case StudyStatus::kSuccessful:
      return "successful";
    case StudyStatus::kFailed:
      return "failed";
    case StudyStatus::kDismissed:
      return "dismissed";
  }
  return "failed";
}

std::optional<StudyStatus> ParseStudyStatus(std::string_view name) {
  for (StudyStatus s : kAllStudyStatuses) {
    if (name == Name(s)) return s;
  }
  return std::nullopt;
}

std::string StudyStatusList() {
  std::string out;
  for (StudyStatus s : kAllStudyStatuses) {
    if (!out.empty()) out += ", ";
    out += Name(s);
  }
  return out;
}

}  // namespace platoonlab::study
