// RFC 9457 problem details: the one error envelope of every error path
// (application/problem+json with type, title, status, detail[, errors]).
#ifndef PLATOONLAB_API_PROBLEM_H_
#define PLATOONLAB_API_PROBLEM_H_

#include <string>
#include <vector>

#include "api/http_types.h"
#include "simcore/status.h"

namespace platoonlab::api {

using simcore::Status;

inline constexpr const char* kProblemContentType = "application/problem+json";
// [s] what a 503 asks the client to wait before trying again.
inline constexpr int kRetryAfterS = 2;

struct FieldError {
  std::string field;    // "iterations", "mpr.step", "params.sd.time_headway_s"
  std::string message;  // names the value and the valid range
};

// The standard reason phrase of `status` ("Not Found").
const char* StatusTitle(int status);

ApiResponse Problem(int status, const std::string& detail);
ApiResponse ValidationProblem(const std::vector<FieldError>& errors);

// The HTTP status of a failed Status: the one mapping of codes to HTTP.
// busy, I/O error, resource exhausted, cancelled (shutting down) -> 503 (try
// again: the answer carries Retry-After); not found -> 404; invalid argument
// -> 400; corruption and internal -> 500.
int HttpStatusOf(const Status& s);
// The problem answer for a failed Status; `context` starts the detail
// ("storage error: database is locked").
ApiResponse StatusProblem(const Status& s,
                          const std::string& context = "storage error");
// The body alone, for the HTTP layer's own error paths.
// `request_id` (when not empty) becomes the member "request_id".
std::string ProblemBody(int status, const std::string& detail,
                        const std::vector<FieldError>& errors = {},
                        const std::string& request_id = "");

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_PROBLEM_H_
