// RFC 9457 problem details: the one error envelope of every error path
// (application/problem+json with type, title, status, detail[, errors]).
#ifndef PLATOONLAB_API_PROBLEM_H_
#define PLATOONLAB_API_PROBLEM_H_

#include <string>
#include <vector>

#include "api/http_types.h"
#include "simcore/status.h"

namespace platoonlab::api {

inline constexpr const char* kProblemContentType = "application/problem+json";

struct FieldError {
  std::string field;    // "iterations", "mpr.step", "params.sd.time_headway_s"
  std::string message;  // names the value and the valid range
};

// The standard reason phrase of `status` ("Not Found").
const char* StatusTitle(int status);

ApiResponse Problem(int status, const std::string& detail);
ApiResponse ValidationProblem(const std::vector<FieldError>& errors);
// The body alone, for the HTTP layer's own error paths.
std::string ProblemBody(int status, const std::string& detail,
                        const std::vector<FieldError>& errors = {});

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_PROBLEM_H_
