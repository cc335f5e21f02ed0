// The service's own resources: authentication, /healthz, /metrics, the
// OpenAPI document and /api/v1/algorithms.
#include "api/handlers.h"
#include "api/json_response.h"
#include "api/openapi.h"
#include "api/problem.h"
#include "api/query.h"
#include "api/study_resource.h"
#include "jobs/chunk.h"
#include "simcore/catalogue.h"
#include "simcore/param_registry.h"
#include "store/migrations.h"
#include "store/token_store.h"

namespace platoonlab::api {
namespace {

Json JNum(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

}  // namespace

std::optional<ApiResponse> Handlers::Authenticate(ApiRequest& req) {
  if (!options_.auth) {
    req.principal = {"local", true};
    return std::nullopt;
  }
  auto deny = [](const std::string& detail) {
    ApiResponse r = Problem(401, detail);
    r.SetHeader("WWW-Authenticate", "Bearer realm=\"platoonlab\"");
    return r;
  };
  std::optional<std::string> h = req.Header("authorization");
  if (!h)
    return deny(
        "an API token is required: Authorization: Bearer <token> "
        "(platoonlab token create --db FILE --user NAME)");
  if (h->size() < 8 || h->compare(0, 7, "Bearer ") != 0) {
    auth_throttle_->Failed(req.remote_addr);
    return deny("the Authorization header must be 'Bearer <token>'");
  }
  const std::string token = h->substr(7);
  if (int retry_s = 0;
      auth_throttle_->Blocked(req.remote_addr, token, &retry_s)) {
    ApiResponse r =
        Problem(429, "too many failed authentications from " + req.remote_addr +
                         " (more than " + std::to_string(AuthThrottle::kBurst) +
                         "); retry after " + std::to_string(retry_s) + " s");
    r.SetHeader("Retry-After", std::to_string(retry_s));
    return r;
  }
  std::optional<store::TokenRow> row;
  Status s = reads_->With([&](store::StudyStore& st) {
    return store::FindToken(st.connection(), token, &row);
  });
  if (!s.ok()) return StatusProblem(s);
  if (!row) {
    auth_throttle_->Failed(req.remote_addr);
    return deny("the API token is unknown or revoked");
  }
  auth_throttle_->Succeeded(token);
  req.principal = {row->user, row->admin};
  return std::nullopt;
}

ApiResponse Handlers::Health(ApiRequest&) {
  // Degraded while a storage fault holds commits back: studies stay running,
  // their progress frozen, and resume by themselves once it passes.
  const store::Writer::Health storage = service_->storage_health();
  if (storage.fault != store::StorageFault::kNone) {
    ApiResponse r =
        JsonResponse(503, {{"status", "degraded"},
                           {"reason", store::StorageFaultName(storage.fault)},
                           {"schema_version", store::SchemaVersion()}});
    r.SetHeader("Retry-After", std::to_string(kRetryAfterS));
    return r;
  }
  // Degraded too while the executor cannot make progress (a stalled spool).
  const std::string problem = service_->executor()->HealthProblem();
  if (!problem.empty()) {
    ApiResponse r =
        JsonResponse(503, {{"status", "degraded"},
                           {"reason", problem},
                           {"schema_version", store::SchemaVersion()}});
    r.SetHeader("Retry-After", std::to_string(kRetryAfterS));
    return r;
  }
  return JsonResponse(
      200, {{"status", "ok"}, {"schema_version", store::SchemaVersion()}});
}

ApiResponse Handlers::Metrics(ApiRequest&) {
  ApiResponse r;
  r.content_type = "text/plain; version=0.0.4";
  r.body = options_.metrics_text ? options_.metrics_text() : "";
  return r;
}

ApiResponse Handlers::Limits(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {})) return *bad;
  const study::CostLimits& c = options_.limits;
  const TransportLimits& t = options_.transport;
  const jobs::ServiceOptions& q = service_->options();
  Json j = Json::object();
  j["max_body_bytes"] = t.max_body_bytes;
  j["max_header_bytes"] = t.max_header_bytes;
  j["max_headers"] = t.max_headers;
  j["read_timeout_s"] = t.read_timeout_s;
  j["http_threads"] = t.http_threads;
  j["max_connections_per_address"] = t.max_connections_per_address;
  j["max_idle_connections"] = t.max_idle_connections;
  j["keep_alive_timeout_s"] = t.keep_alive_timeout_s;
  j["max_lagging_readers"] = t.max_lagging_readers;
  j["min_send_rate_bytes_per_s"] = t.min_send_rate_bytes_per_s;
  j["send_rate_window_s"] = t.send_rate_window_s;
  j["failed_auth_burst"] = AuthThrottle::kBurst;
  j["failed_auth_refill_s"] = AuthThrottle::kRefill.count();
  j["max_json_depth"] = study::kMaxJsonDepth;
  j["max_name_bytes"] = kMaxNameLength;
  j["max_iterations_per_point"] = study::kMaxIterationsPerPoint;
  j["max_mpr_points"] = study::kMaxMprPoints;
  j["max_study_iterations"] = q.max_study_iterations;
  j["max_active_studies"] = q.max_active_studies;
  j["max_study_cost"] = c.max_study_cost;
  j["max_chunk_memory_bytes"] = c.max_chunk_bytes;
  j["max_summary_bytes"] = c.max_summary_bytes;
  j["max_trajectory_cost"] = c.max_trajectory_cost;
  j["max_trajectory_samples"] = c.max_trajectory_samples;
  j["trajectory_workers"] = options_.trajectory_workers;
  j["trajectory_queue"] = options_.trajectory_queue;
  j["summary_cache_bytes"] = summaries_->capacity_bytes();
  j["max_page_size"] = kMaxPageSize;
  j["max_record_page"] = kMaxRecordPage;
  // The caller's stored-data quota (an admin's override, or the server's)
  // and what the caller keeps.
  jobs::StoredQuota stored;
  Status s = service_->StoredQuotaOf(req.principal.user, &stored);
  if (!s.ok()) return StatusProblem(s);
  j["max_stored_studies_per_owner"] = stored.max_studies;
  j["max_stored_bytes_per_owner"] = stored.max_bytes;
  j["stored_studies"] = stored.use.studies;
  j["stored_bytes"] = stored.use.bytes;
  j["retention_days"] = service_->options().retention_days > 0
                            ? Json(service_->options().retention_days)
                            : Json(nullptr);
  return JsonResponse(200, j);
}

ApiResponse Handlers::OpenApi(ApiRequest&) {
  ApiResponse r;
  r.body = OpenApiDocument();
  return r;
}

ApiResponse Handlers::Algorithms(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {})) return *bad;
  // The catalogue's rows (simcore/catalogue.h).
  const simcore::Params defaults;
  Json algs = Json::array();
  for (const simcore::AlgorithmInfo& a : simcore::AlgorithmCatalogue()) {
    algs.push_back(
        {{"name", a.name},
         {"description", a.description},
         {"parameters", simcore::ParamKeysOf(a)},
         {"cost_weight", JNum(a.cost_weight(defaults))},
         {"chunk_size_class", simcore::ChunkSizeClassName(a.chunk_size_class)},
         {"chunk_iterations", jobs::ChunkSizeFor(a.chunk_size_class)},
         {"paper", a.paper}});
  }
  Json drivers = Json::array();
  for (const simcore::DriverModelInfo& d : simcore::DriverModelCatalogue())
    drivers.push_back({{"name", d.name}, {"description", d.description}});
  Json params = Json::array();
  for (const simcore::ParamInfo& p : simcore::ParamRegistry()) {
    Json j = Json::object();
    j["key"] = p.key;
    j["unit"] = p.unit;
    const char* kind = p.kind == simcore::ParamKind::kReal      ? "real"
                       : p.kind == simcore::ParamKind::kInteger ? "integer"
                       : p.kind == simcore::ParamKind::kList    ? "list"
                                                                : "choice";
    if (p.kind == simcore::ParamKind::kList) {
      j["default"] = p.get_text(simcore::Params{});  // "" (none)
    } else if (p.kind == simcore::ParamKind::kChoice) {
      j["default"] = p.FormatValue(p.DefaultValue());
    } else if (p.kind == simcore::ParamKind::kInteger) {
      j["default"] = static_cast<int64_t>(p.DefaultValue());
    } else {
      j["default"] = p.DefaultValue();
    }
    j["min"] = JNum(p.min);
    j["max"] = JNum(p.max);
    j["min_exclusive"] = p.min_exclusive;
    j["max_exclusive"] = p.max_exclusive;
    j["kind"] = kind;
    if (p.kind == simcore::ParamKind::kChoice) j["choices"] = p.choices;
    j["range"] = p.RangeText();
    j["description"] = p.description;
    params.push_back(std::move(j));
  }
  return JsonResponse(200, {{"algorithms", algs},
                            {"driver_models", drivers},
                            {"parameters", params}});
}

}  // namespace platoonlab::api
