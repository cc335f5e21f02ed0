// Studies: submit, list, read, cancel, and the summary of one.
#include <algorithm>

#include "api/handlers.h"
#include "api/json_response.h"
#include "api/query.h"
#include "api/study_resource.h"
#include "api/summary_json.h"
#include "study/request_hash.h"

namespace platoonlab::api {
namespace {

// True when the study resource lists its cluster jobs, which change without
// its row (so its text cannot be reused for an equal row).
bool ListsJobs(jobs::StudyService* service) {
  return std::string(service->executor()->name()) == "slurm";
}

// The study as the resource shows it: its row, and where its chunks run
// (the server's executor and, on a cluster, the study's jobs).
Json StudyJson(const study::StudyRow& row, jobs::StudyService* service) {
  Json j = StudyToJson(row);
  jobs::ChunkExecutor* executor = service->executor();
  j["executor"] = executor->name();
  if (ListsJobs(service)) {
    Json jobs = Json::array();
    for (const jobs::ExecutorJob& job : executor->Jobs(row.id))
      jobs.push_back(
          {{"id", job.id}, {"array", job.array}, {"state", job.state}});
    j["slurm"] = {{"jobs", std::move(jobs)}};
  }
  return j;
}

// 422: the study is well-formed but beyond a limit. `errors` names the
// parameters of each exceeded limit; `limits` gives the figures.
ApiResponse CostProblem(const std::vector<study::CostViolation>& over) {
  std::string detail = over[0].message;
  for (size_t i = 1; i < over.size(); ++i) detail += "; " + over[i].message;
  Json j = Json::object();
  j["type"] = "about:blank";
  j["title"] = StatusTitle(422);
  j["status"] = 422;
  j["detail"] = detail;
  Json errors = Json::array();
  Json limits = Json::array();
  for (const study::CostViolation& v : over) {
    errors.push_back({{"field", v.parameters}, {"message", v.message}});
    limits.push_back({{"limit", v.limit},
                      {"parameters", v.parameters},
                      {"predicted", v.predicted},
                      {"allowed", v.allowed}});
  }
  j["errors"] = std::move(errors);
  j["limits"] = std::move(limits);
  ApiResponse r = JsonResponse(422, j);
  r.content_type = kProblemContentType;
  return r;
}

// 429: the owner keeps as much as its stored-data quota allows. Not
// transient (no Retry-After): a purge frees it at once.
ApiResponse StoredQuotaProblem(const std::string& owner, bool studies,
                               const jobs::StoredQuota& q) {
  const char* quota =
      studies ? "max_stored_studies_per_owner" : "max_stored_bytes_per_owner";
  const int64_t limit = studies ? q.max_studies : q.max_bytes;
  const std::string use = std::to_string(q.use.studies) + " studies (" +
                          std::to_string(q.use.bytes) + " bytes)";
  Json j = Json::object();
  j["type"] = "about:blank";
  j["title"] = StatusTitle(429);
  j["status"] = 429;
  j["detail"] = "user '" + owner + "' keeps " + use + "; the quota " + quota +
                " is " + std::to_string(limit) +
                (studies ? " studies" : " bytes") +
                ": purge studies to free it (DELETE "
                "/api/v1/studies/{id}?purge=true; dismissed and failed ones "
                "first)";
  j["quota"] = quota;
  j["limit"] = limit;
  j["stored_studies"] = q.use.studies;
  j["stored_bytes"] = q.use.bytes;
  j["purge"] = "DELETE /api/v1/studies/{id}?purge=true";
  ApiResponse r = JsonResponse(429, j);
  r.content_type = kProblemContentType;
  return r;
}

}  // namespace

std::optional<ApiResponse> Handlers::ReplayUnderWiderRanges(
    const std::string& body, const std::string& owner, const std::string& key) {
  if (key.empty()) return std::nullopt;
  study::StudySpec spec;
  std::vector<FieldError> errors;
  ParseStudyRequest(body, &spec, &errors, study::ParamRanges::kAsStored);
  if (!errors.empty()) return std::nullopt;
  return ReplayIfStored(spec, owner, key);
}

std::optional<ApiResponse> Handlers::ReplayUnderFormerSolver(
    const std::string& body, const study::StudySpec& spec,
    const std::string& owner, const std::string& key) {
  if (key.empty() ||
      spec.params.tked.algorithm != simcore::TkedAlgorithm::kNewton ||
      std::find(spec.algorithms.begin(), spec.algorithms.end(),
                simcore::Algorithm::kTKED) == spec.algorithms.end()) {
    return std::nullopt;
  }
  // A body that names newton asks for it; one that does not meant lbfgs when
  // lbfgs was the default (docs/tked.md section 3).
  const nlohmann::json doc = nlohmann::json::parse(body, nullptr, false);
  if (!doc.is_object() ||
      (doc.contains("params") && doc["params"].is_object() &&
       doc["params"].contains("tked.algorithm"))) {
    return std::nullopt;
  }
  study::StudySpec former = spec;
  former.params.tked.algorithm = simcore::TkedAlgorithm::kLbfgs;
  return ReplayIfStored(former, owner, key);
}

std::optional<ApiResponse> Handlers::ReplayIfStored(
    const study::StudySpec& spec, const std::string& owner,
    const std::string& key) {
  std::optional<std::pair<std::string, int64_t>> found;
  std::optional<study::StudyRow> row;
  Status s = reads_->With([&](store::StudyStore& st) {
    Status r = st.FindIdempotencyKey(owner, key, &found);
    if (r.ok() && found && found->first == study::RequestHash(spec))
      r = st.GetStudy(found->second, &row);
    return r;
  });
  if (!s.ok() || !row) return std::nullopt;
  ApiResponse r = JsonResponse(200, StudyJson(*row, service_));
  r.SetHeader("Location", "/api/v1/studies/" + std::to_string(row->id));
  r.SetHeader("Idempotent-Replayed", "true");
  return r;
}

ApiResponse Handlers::CreateStudy(ApiRequest& req) {
  // First: the HTTP layer parses a form body into the query parameters.
  const std::string type = req.Header("content-type").value_or("");
  const std::string media = type.substr(0, type.find(';'));
  if (media != "application/json") {
    return Problem(415, "the body must be application/json (got '" +
                            type.substr(0, 60) + "')");
  }
  if (auto bad = CheckQuery(req, {})) return *bad;
  std::string key = req.Header("idempotency-key").value_or("");
  if (req.Header("idempotency-key")) {
    bool ok = !key.empty() && key.size() <= 200;
    for (unsigned char c : key) ok = ok && c > 32 && c < 127;
    if (!ok) {
      return ValidationProblem(
          {{"Idempotency-Key", "must be 1 to 200 visible ASCII characters"}});
    }
  }
  study::StudySpec spec;
  std::vector<FieldError> errors;
  ParseStudyRequest(req.body, &spec, &errors);
  if (!errors.empty()) {
    // A replay of a request accepted before a range was tightened still
    // finds its study: same key, same request (hashed as it was stored).
    if (std::optional<ApiResponse> replay =
            ReplayUnderWiderRanges(req.body, req.principal.user, key)) {
      return *replay;
    }
    return ValidationProblem(errors);
  }
  // Everything the server accepts it can finish: the cost model's figures
  // against the server's limits, before anything is stored.
  const std::vector<study::CostViolation> over =
      study::CheckCost(study::EstimateCost(spec), options_.limits);
  if (!over.empty()) return CostProblem(over);

  jobs::SubmitResult result;
  int64_t id = 0;
  jobs::StoredQuota quota;
  Status s =
      service_->Submit(spec, req.principal.user, key, &result, &id, &quota);
  if (!s.ok()) return StatusProblem(s);
  const auto& opt = service_->options();
  switch (result) {
    case jobs::SubmitResult::kTooManyIterations:
      return Problem(
          429, "the study has " + std::to_string(study::IterationsTotal(spec)) +
                   " iterations over all algorithms and MPRs; the limit per "
                   "study is " +
                   std::to_string(opt.max_study_iterations));
    case jobs::SubmitResult::kTooManyActive:
      return Problem(429, "user '" + req.principal.user + "' already has " +
                              std::to_string(opt.max_active_studies) +
                              " active studies; the limit is " +
                              std::to_string(opt.max_active_studies) +
                              " (cancel one or wait for it to finish)");
    case jobs::SubmitResult::kTooManyStoredStudies:
      return StoredQuotaProblem(req.principal.user, true, quota);
    case jobs::SubmitResult::kTooManyStoredBytes:
      return StoredQuotaProblem(req.principal.user, false, quota);
    case jobs::SubmitResult::kKeyConflict:
      // The same request, stored while lbfgs was the default: its study.
      if (std::optional<ApiResponse> replay = ReplayUnderFormerSolver(
              req.body, spec, req.principal.user, key)) {
        return *replay;
      }
      return Problem(422, "Idempotency-Key '" + key +
                              "' was used for a different request "
                              "(study " +
                              std::to_string(id) + ")");
    case jobs::SubmitResult::kCreated:
    case jobs::SubmitResult::kReplayed:
      break;
  }
  std::optional<study::StudyRow> row;
  s = reads_->With(
      [&](store::StudyStore& st) { return st.GetStudy(id, &row); });
  if (!s.ok()) return StatusProblem(s);
  if (!row) return Problem(500, "study " + std::to_string(id) + " vanished");
  ApiResponse r =
      JsonResponse(result == jobs::SubmitResult::kCreated ? 201 : 200,
                   StudyJson(*row, service_));
  r.SetHeader("Location", "/api/v1/studies/" + std::to_string(id));
  if (result == jobs::SubmitResult::kReplayed)
    r.SetHeader("Idempotent-Replayed", "true");
  return r;
}

ApiResponse Handlers::ListStudies(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {"status", "owner", "limit", "cursor"}))
    return *bad;
  std::vector<FieldError> errors;
  store::StudyFilter f;
  const std::string status = req.Query("status").value_or("");
  if (req.Query("status")) {
    f.status = study::ParseStudyStatus(status);
    if (!f.status) {
      errors.push_back({"status", Quote(status) + " is not one of " +
                                      study::StudyStatusList()});
    }
  }
  f.owner = req.Query("owner").value_or("");
  int64_t limit = 0, cursor = 0;
  QueryInt(req, "limit", 1, kMaxPageSize, kDefaultPageSize, &limit, &errors);
  QueryInt(req, "cursor", 1, INT64_MAX, 0, &cursor, &errors);
  if (!errors.empty()) return ValidationProblem(errors);
  f.limit =
      static_cast<int>(limit) + 1;  // one more tells whether a next page exists
  f.before_id = cursor;
  std::vector<study::StudyRow> rows;
  Status s = reads_->With(
      [&](store::StudyStore& st) { return st.ListStudies(f, &rows); });
  if (!s.ok()) return StatusProblem(s);
  Json list = Json::array();
  Json next = nullptr;
  for (size_t i = 0; i < rows.size() && i < static_cast<size_t>(limit); ++i) {
    list.push_back(StudyJson(rows[i], service_));
  }
  if (rows.size() > static_cast<size_t>(limit)) {
    next = Link("/api/v1/studies",
                {{"status", status},
                 {"owner", f.owner},
                 {"limit", std::to_string(limit)},
                 {"cursor", std::to_string(rows[limit - 1].id)}});
  }
  return JsonResponse(200, {{"studies", list}, {"next", next}});
}

ApiResponse Handlers::GetStudy(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {})) return *bad;
  study::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  if (ListsJobs(service_)) return JsonResponse(200, StudyJson(row, service_));
  ApiResponse r;
  r.status = 200;
  r.body = study_bodies_->Get(
      row, [&] { return JsonResponse(200, StudyJson(row, service_)).body; });
  return r;
}

ApiResponse Handlers::DeleteStudy(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {"purge"})) return *bad;
  const std::string purge_text = req.Query("purge").value_or("false");
  if (purge_text != "true" && purge_text != "false") {
    return ValidationProblem(
        {{"purge", Quote(purge_text) + " is not true or false"}});
  }
  study::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  if (row.owner != req.principal.user && !req.principal.admin) {
    return Problem(403, "study " + std::to_string(row.id) + " belongs to '" +
                            row.owner +
                            "'; only its owner or an admin may cancel it");
  }
  jobs::CancelResult result;
  Status s = service_->Cancel(row.id, purge_text == "true", &result);
  if (!s.ok()) return StatusProblem(s);
  if (result == jobs::CancelResult::kNotFound) {
    return Problem(404, "there is no study " + std::to_string(row.id));
  }
  if (result == jobs::CancelResult::kFinished) {
    return Problem(409,
                   "study " + std::to_string(row.id) + " is already " +
                       study::Name(row.status) +
                       "; nothing to cancel (?purge=true deletes its records)");
  }
  summaries_->Forget(row.id);
  std::optional<study::StudyRow> now;
  s = reads_->With(
      [&](store::StudyStore& st) { return st.GetStudy(row.id, &now); });
  if (!s.ok() || !now) return StatusProblem(s);
  return JsonResponse(200, StudyJson(*now, service_));
}

ApiResponse Handlers::Summary(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {"schema"})) return *bad;
  // ?schema=2: platoonlab.summary/2 (the safety measures); 1, the default,
  // stays byte for byte as it was.
  int64_t schema = 1;
  std::vector<FieldError> errors;
  QueryInt(req, "schema", kSummarySchemaMin, kSummarySchemaMax, 1, &schema,
           &errors);
  if (!errors.empty()) return ValidationProblem(errors);
  study::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  std::shared_ptr<const SummaryDoc> doc;
  Status s = summaries_->Get(row, &doc, static_cast<int>(schema));
  if (!s.ok()) return StatusProblem(s);
  ApiResponse r;
  r.body = doc->body;
  r.SetHeader("ETag", doc->etag);
  return r;
}

}  // namespace platoonlab::api
