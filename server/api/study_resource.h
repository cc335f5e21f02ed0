// The study resource of the REST API: the POST body -> StudySpec (strict:
// unknown fields, wrong types and out-of-range values are errors naming the
// field), and the stored row -> the resource JSON.
#ifndef PLATOONLAB_API_STUDY_RESOURCE_H_
#define PLATOONLAB_API_STUDY_RESOURCE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "api/problem.h"
#include "api/summary_json.h"
#include "study/config_json.h"
#include "study/study_row.h"
#include "study/study_spec.h"

namespace platoonlab::api {

inline constexpr size_t kMaxNameLength = 200;  // [bytes]

// Parses and validates a POST /api/v1/studies body. Every problem found is
// appended to `errors`; the spec is usable only when `errors` stays empty.
// With ParamRanges::kAsStored the parameters' ranges and relations are not
// checked: a request replayed under an Idempotency-Key may have been accepted
// under wider ranges than today's.
void ParseStudyRequest(const std::string& body, study::StudySpec* spec,
                       std::vector<FieldError>* errors,
                       study::ParamRanges ranges = study::ParamRanges::kCheck);

// The resource document of GET /api/v1/studies/{id}.
Json StudyToJson(const study::StudyRow& row);

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_STUDY_RESOURCE_H_
