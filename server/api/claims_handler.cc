// /claims: the paper's claims checked on a finished study, as stored when it
// finished (jobs/claims_builder.cc); a request never scans the records.
#include "api/handlers.h"
#include "api/query.h"
#include "api/study_resource.h"
#include "study/claims_marker.h"
#include "study/study_plan.h"

namespace platoonlab::api {

ApiResponse Handlers::Claims(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {})) return *bad;
  study::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  const std::string which = "study " + std::to_string(row.id);
  if (row.status != study::StudyStatus::kSuccessful) {
    return Problem(409, which + " is " + study::Name(row.status) +
                            "; its claims are checked once it is successful");
  }
  std::optional<std::string> document;
  Status s = reads_->With(
      [&](store::StudyStore& st) { return st.GetClaims(row.id, &document); });
  if (!s.ok()) return StatusProblem(s);
  if (!document) {
    // The builder runs right after the last chunk's commit (and on start for
    // studies that finished before): a moment, not an error.
    ApiResponse r = Problem(503, which +
                                     " is successful; its claims are being "
                                     "checked (try again shortly)");
    r.SetHeader("Retry-After", std::to_string(kRetryAfterS));
    return r;
  }
  ApiResponse r;
  if (*document == study::kClaimsNotCovered) {
    // Stored as a marker (a study that is not the paper's design): the
    // document of no records, with this study's provenance.
    study::StudyPlan plan;
    s = study::PlanFromRow(row, &plan);
    if (!s.ok()) return StatusProblem(s);
    r.body = study::ClaimsDocumentText(study::PointsOnlyClaims(plan), row);
    return r;
  }
  r.body = std::move(*document);
  return r;
}

}  // namespace platoonlab::api
