// The study resource of the REST API: the POST body -> StudySpec (strict:
// unknown fields, wrong types and out-of-range values are errors naming the
// field), the stored row -> the resource JSON, and the row -> what the workers
// need.
#ifndef PLATOONLAB_API_STUDY_RESOURCE_H_
#define PLATOONLAB_API_STUDY_RESOURCE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "api/problem.h"
#include "api/study_spec.h"
#include "api/summary_json.h"
#include "simcore/params.h"
#include "store/study_store.h"

namespace platoonlab::api {

inline constexpr size_t kMaxNameLength = 200;  // [bytes]

// Parses and validates a POST /api/v1/studies body. Every problem found is
// appended to `errors`; the spec is usable only when `errors` stays empty.
void ParseStudyRequest(const std::string& body, StudySpec* spec,
                       std::vector<FieldError>* errors);

// SHA-256 of the validated request in canonical form (for Idempotency-Key).
std::string RequestHash(const StudySpec& spec);

// The row as stored for a new study owned by `owner`.
store::StudyRow NewStudyRow(const StudySpec& spec, const std::string& owner,
                            const std::string& now);

// The study as the workers and the summary see it, rebuilt from its row.
struct StudyPlan {
  int64_t id = 0;
  std::string owner;
  int64_t seed = 0;
  int64_t iterations = 0;  // per point
  std::vector<simcore::Algorithm> algorithms;
  std::vector<double> mprs;
  simcore::Params params;
  int points() const {
    return static_cast<int>(algorithms.size() * mprs.size());
  }
};
Status PlanFromRow(const store::StudyRow& row, StudyPlan* out);

// The resource document of GET /api/v1/studies/{id}.
Json StudyToJson(const store::StudyRow& row);

// Current UTC time, RFC 3339 with seconds ("2026-12-14T23:59:59Z").
std::string NowUtc();

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_STUDY_RESOURCE_H_
