// Reading a request's path and query: strict parameter lists, integers in a
// range, the study of the path, a study's algorithm and MPR by name, and the
// keyset cursors of the record lists. Every error names the parameter, the
// value (a short excerpt) and what is valid.
#ifndef PLATOONLAB_API_QUERY_H_
#define PLATOONLAB_API_QUERY_H_

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "api/http_types.h"
#include "api/problem.h"
#include "store/study_store.h"
#include "store/writer.h"
#include "study/config_json.h"
#include "study/study_plan.h"

namespace platoonlab::api {

using study::Json;

// 'text', cut to its first 40 bytes: how an error message shows a value.
std::string Quote(const std::string& text);

// The whole of `text` as an integer (or a finite number).
bool ParseInt(const std::string& text, int64_t* out);
bool ParseReal(const std::string& text, double* out);

// `path` with the non-empty query parameters `q`, URL-encoded.
std::string Link(const std::string& path,
                 const std::vector<std::pair<std::string, std::string>>& q);

// Unknown or repeated query parameters: the 400 answer naming them.
std::optional<ApiResponse> CheckQuery(const ApiRequest& req,
                                      std::set<std::string> allowed);

// An integer query parameter in [lo, hi] (absent: `fallback`); false (error
// appended) otherwise.
bool QueryInt(const ApiRequest& req, const std::string& name, int64_t lo,
              int64_t hi, int64_t fallback, int64_t* out,
              std::vector<FieldError>* errors);

// The study of path parameter 0, or the 400/404 (or storage error) answer.
std::optional<ApiResponse> LoadStudy(store::ReadPool* reads,
                                     const ApiRequest& req,
                                     study::StudyRow* row);

// The same, and the plan rebuilt from it.
std::optional<ApiResponse> LoadStudyPlan(store::ReadPool* reads,
                                         const ApiRequest& req,
                                         study::StudyRow* row,
                                         study::StudyPlan* plan);

// The index of `text` in the study's MPR list / the algorithm named `text`
// among the study's; false (error appended) otherwise.
bool FindMpr(const study::StudyPlan& plan, const std::string& text, int* index,
             std::vector<FieldError>* errors);
// The query parameters a sweep adds ("sweep.<key>"), those of `req` that
// look like one (accepted by CheckQuery before the study is read).
inline constexpr const char* kSweepQueryPrefix = "sweep.";
std::set<std::string> SweepQueryNames(const ApiRequest& req);
// The grid points (stored mpr_index, study/sweep.h) that ?mpr= and
// ?sweep.<key>= name together: every swept key's filter must be one of the
// study's keys and name one of its values. `*filtered` false when neither
// is given. False (errors appended) otherwise.
bool FindGridPoints(const study::StudyPlan& plan, const ApiRequest& req,
                    std::vector<int>* out, bool* filtered,
                    std::vector<FieldError>* errors);
// {"<key>": value, ...} of grid point `grid` (null without a sweep).
Json SweepValuesJson(const study::StudyPlan& plan, int grid);
bool FindAlgorithm(const study::StudyPlan& plan, const std::string& text,
                   simcore::Algorithm* out, std::vector<FieldError>* errors);

// The keyset cursor of /iterations ("<algorithm>:<mpr_index>:<iteration>")
// and /crashes (":<car>" more), as given in a page's `next` link.
std::string CursorOf(const store::IterationRow& row);
std::string CursorOf(const store::CrashRow& row);
// Moves the filter's cursor past `row` (the next page starts after it).
void AdvanceCursor(const store::IterationRow& row, store::RecordFilter* filter);
void AdvanceCursor(const store::CrashRow& row, store::RecordFilter* filter);
// Reads a cursor into the filter's `after_*` key; false (error appended)
// when it is not one of this list.
bool ParseCursor(const std::string& text, bool crashes,
                 store::RecordFilter* filter, std::vector<FieldError>* errors);

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_QUERY_H_
