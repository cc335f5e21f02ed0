// A study as it is stored: one row of the `studies` table, mapped to domain
// values by store/ (the only code that writes its SQL). The request parts are
// kept as the JSON text they were accepted with, so that a study resumes with
// exactly that configuration whatever later versions change.
#ifndef PLATOONLAB_STUDY_STUDY_ROW_H_
#define PLATOONLAB_STUDY_STUDY_ROW_H_

#include <cstdint>
#include <optional>
#include <string>

#include "study/study_spec.h"
#include "study/study_status.h"

namespace platoonlab::study {

struct StudyRow {
  int64_t id = 0;
  std::string name;
  std::string owner;
  StudyStatus status = StudyStatus::kAccepted;
  int64_t seed = 0;
  std::string algorithms_json;  // ["SD","DB"]
  std::string mprs_json;        // [0,0.5,1]
  int64_t iterations = 0;       // per (algorithm, MPR) point
  std::string config_json;      // every resolved parameter
  // [{"key": ..., "values": [...]}, ...] (study/sweep.h); empty: no sweep.
  std::string sweep_json;
  int64_t iterations_done = 0;
  int64_t iterations_total = 0;
  std::string created_at;
  std::optional<std::string> started_at, finished_at, error;

  bool operator==(const StudyRow&) const = default;
};

// The row as stored for a new study owned by `owner` (accepted, nothing done).
StudyRow NewStudyRow(const StudySpec& spec, const std::string& owner,
                     const std::string& now);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_STUDY_ROW_H_
