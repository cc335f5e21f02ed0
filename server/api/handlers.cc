#include "api/handlers.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

#include "api/openapi.h"
#include "api/study_resource.h"
#include "simcore/param_registry.h"
#include "simcore/simulation.h"
#include "store/migrations.h"
#include "store/token_store.h"

namespace platoonlab::api {
namespace {

ApiResponse JsonResponse(int status, const Json& body) {
  ApiResponse r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
           "\n";
  return r;
}

ApiResponse ServerError(const Status& s) {
  return Problem(500, "storage error: " + s.message());
}

bool ParseInt(const std::string& text, int64_t* out) {
  const char* end = text.data() + text.size();
  auto r = std::from_chars(text.data(), end, *out);
  return !text.empty() && r.ec == std::errc() && r.ptr == end;
}

bool ParseReal(const std::string& text, double* out) {
  const char* end = text.data() + text.size();
  auto r = std::from_chars(text.data(), end, *out);
  return !text.empty() && r.ec == std::errc() && r.ptr == end &&
         std::isfinite(*out);
}

std::string UrlEncode(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' ||
        c == ':') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

std::string Link(const std::string& path,
                 const std::vector<std::pair<std::string, std::string>>& q) {
  std::string url = path;
  char sep = '?';
  for (const auto& [k, v] : q) {
    if (v.empty()) continue;
    url += sep + k + "=" + UrlEncode(v);
    sep = '&';
  }
  return url;
}

// Unknown or repeated query parameters are errors naming them.
std::optional<ApiResponse> CheckQuery(const ApiRequest& req,
                                      std::set<std::string> allowed) {
  std::vector<FieldError> errors;
  std::set<std::string> seen;
  for (const auto& [k, v] : req.query) {
    if (!allowed.count(k)) {
      std::string valid;
      for (const auto& a : allowed) valid += (valid.empty() ? "" : ", ") + a;
      errors.push_back({k, "unknown query parameter; valid: " +
                               (valid.empty() ? "none" : valid)});
    } else if (!seen.insert(k).second) {
      errors.push_back({k, "is given more than once"});
    }
  }
  if (errors.empty()) return std::nullopt;
  return ValidationProblem(errors);
}

// An integer query parameter in [lo, hi] (absent: `fallback`).
bool QueryInt(const ApiRequest& req, const std::string& name, int64_t lo,
              int64_t hi, int64_t fallback, int64_t* out,
              std::vector<FieldError>* errors) {
  std::optional<std::string> v = req.Query(name);
  if (!v) {
    *out = fallback;
    return true;
  }
  int64_t x = 0;
  if (!ParseInt(*v, &x) || x < lo || x > hi) {
    errors->push_back(
        {name, "'" + v->substr(0, 40) + "' is not an integer in [" +
                   std::to_string(lo) + ", " + std::to_string(hi) + "]"});
    return false;
  }
  *out = x;
  return true;
}

// The study of path parameter 0, or the 400/404 answer.
std::optional<ApiResponse> LoadStudy(store::ReadPool* reads,
                                     const ApiRequest& req,
                                     store::StudyRow* row) {
  int64_t id = 0;
  const std::string& text = req.path_params.at(0);
  if (!ParseInt(text, &id) || id < 1) {
    return ValidationProblem(
        {{"id", "'" + text.substr(0, 40) +
                    "' is not a study id (a positive integer)"}});
  }
  std::optional<store::StudyRow> found;
  Status s = reads->With(
      [&](store::StudyStore& st) { return st.GetStudy(id, &found); });
  if (!s.ok()) return ServerError(s);
  if (!found) return Problem(404, "there is no study " + std::to_string(id));
  *row = std::move(*found);
  return std::nullopt;
}

// The index of `text` in the study's MPR list; false (error appended)
// otherwise.
bool FindMpr(const StudyPlan& plan, const std::string& text, int* index,
             std::vector<FieldError>* errors) {
  double v = 0;
  std::string valid;
  for (double m : plan.mprs)
    valid += (valid.empty() ? "" : ", ") + FormatNumber(m);
  if (ParseReal(text, &v)) {
    for (size_t i = 0; i < plan.mprs.size(); ++i) {
      if (std::fabs(plan.mprs[i] - v) < 1e-9) {
        *index = static_cast<int>(i);
        return true;
      }
    }
  }
  errors->push_back(
      {"mpr", "'" + text.substr(0, 40) +
                  "' is not an MPR of this study; valid: " + valid});
  return false;
}

bool FindAlgorithm(const StudyPlan& plan, const std::string& text,
                   simcore::Algorithm* out, std::vector<FieldError>* errors) {
  std::string valid;
  for (auto a : plan.algorithms) {
    valid +=
        (valid.empty() ? "" : ", ") + std::string(simcore::AlgorithmName(a));
    if (text == simcore::AlgorithmName(a)) {
      *out = a;
      return true;
    }
  }
  errors->push_back(
      {"algorithm",
       "'" + text.substr(0, 40) +
           "' is not an algorithm of this study; valid: " + valid});
  return false;
}

std::string Num(double v) { return std::isfinite(v) ? FormatNumber(v) : ""; }
Json JNum(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

}  // namespace

Handlers::Handlers(jobs::StudyService* service, store::ReadPool* reads,
                   SummaryCache* summaries, ApiOptions options)
    : service_(service),
      reads_(reads),
      summaries_(summaries),
      options_(std::move(options)) {}

void Handlers::Register(Router* router) {
  auto bind = [this](ApiResponse (Handlers::*fn)(ApiRequest&)) {
    return [this, fn](ApiRequest& req) { return (this->*fn)(req); };
  };
  router->SetAuthenticator(
      [this](ApiRequest& req) { return Authenticate(req); });
  router->Add({"GET", "/healthz", bind(&Handlers::Health), false});
  router->Add({"GET", "/metrics", bind(&Handlers::Metrics), false});
  router->Add({"GET", "/api/v1/openapi.json", bind(&Handlers::OpenApi), false});
  router->Add({"GET", "/api/v1/algorithms", bind(&Handlers::Algorithms), true});
  router->Add({"GET", "/api/v1/studies", bind(&Handlers::ListStudies), true});
  router->Add({"POST", "/api/v1/studies", bind(&Handlers::CreateStudy), true});
  router->Add({"GET", "/api/v1/studies/{id}", bind(&Handlers::GetStudy), true});
  router->Add(
      {"DELETE", "/api/v1/studies/{id}", bind(&Handlers::DeleteStudy), true});
  router->Add(
      {"GET", "/api/v1/studies/{id}/summary", bind(&Handlers::Summary), true});
  router->Add({"GET", "/api/v1/studies/{id}/iterations",
               bind(&Handlers::Iterations), true});
  router->Add(
      {"GET", "/api/v1/studies/{id}/crashes", bind(&Handlers::Crashes), true});
  router->Add({"GET", "/api/v1/studies/{id}/trajectory",
               bind(&Handlers::Trajectory), true});
}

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
    return deny("the Authorization header must be 'Bearer <token>'");
  }
  const std::string token = h->substr(7);
  std::optional<store::TokenRow> row;
  Status s = reads_->With([&](store::StudyStore& st) {
    return store::FindToken(st.connection(), token, &row);
  });
  if (!s.ok()) return ServerError(s);
  if (!row) return deny("the API token is unknown or revoked");
  req.principal = {row->user, row->admin};
  return std::nullopt;
}

ApiResponse Handlers::Health(ApiRequest&) {
  return JsonResponse(
      200, {{"status", "ok"}, {"schema_version", store::SchemaVersion()}});
}

ApiResponse Handlers::Metrics(ApiRequest&) {
  ApiResponse r;
  r.content_type = "text/plain; version=0.0.4";
  r.body = options_.metrics_text ? options_.metrics_text() : "";
  return r;
}

ApiResponse Handlers::OpenApi(ApiRequest&) {
  ApiResponse r;
  r.body = OpenApiDocument();
  return r;
}

ApiResponse Handlers::Algorithms(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {})) return *bad;
  Json algs = Json::array();
  for (simcore::Algorithm a : simcore::AllAlgorithms()) {
    algs.push_back({{"name", simcore::AlgorithmName(a)},
                    {"description", simcore::AlgorithmDescription(a)}});
  }
  Json params = Json::array();
  for (const simcore::ParamInfo& p : simcore::ParamRegistry()) {
    Json j = Json::object();
    j["key"] = p.key;
    j["unit"] = p.unit;
    const char* kind = p.kind == simcore::ParamKind::kReal      ? "real"
                       : p.kind == simcore::ParamKind::kInteger ? "integer"
                                                                : "choice";
    if (p.kind == simcore::ParamKind::kChoice) {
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
  return JsonResponse(200, {{"algorithms", algs}, {"parameters", params}});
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
  StudySpec spec;
  std::vector<FieldError> errors;
  ParseStudyRequest(req.body, &spec, &errors);
  if (!errors.empty()) return ValidationProblem(errors);

  jobs::SubmitResult result;
  int64_t id = 0;
  Status s = service_->Submit(spec, req.principal.user, key, &result, &id);
  if (!s.ok()) return ServerError(s);
  const auto& opt = service_->options();
  switch (result) {
    case jobs::SubmitResult::kTooManyIterations:
      return Problem(
          429, "the study has " +
                   std::to_string(spec.iterations *
                                  static_cast<int64_t>(spec.algorithms.size() *
                                                       spec.mprs.size())) +
                   " iterations over all algorithms and MPRs; the limit per "
                   "study is " +
                   std::to_string(opt.max_study_iterations));
    case jobs::SubmitResult::kTooManyActive:
      return Problem(429, "user '" + req.principal.user + "' already has " +
                              std::to_string(opt.max_active_studies) +
                              " active studies; the limit is " +
                              std::to_string(opt.max_active_studies) +
                              " (cancel one or wait for it to finish)");
    case jobs::SubmitResult::kKeyConflict:
      return Problem(422, "Idempotency-Key '" + key +
                              "' was used for a different request "
                              "(study " +
                              std::to_string(id) + ")");
    case jobs::SubmitResult::kCreated:
    case jobs::SubmitResult::kReplayed:
      break;
  }
  std::optional<store::StudyRow> row;
  s = reads_->With(
      [&](store::StudyStore& st) { return st.GetStudy(id, &row); });
  if (!s.ok()) return ServerError(s);
  if (!row) return Problem(500, "study " + std::to_string(id) + " vanished");
  ApiResponse r = JsonResponse(
      result == jobs::SubmitResult::kCreated ? 201 : 200, StudyToJson(*row));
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
  f.status = req.Query("status").value_or("");
  static const std::set<std::string> kStatuses = {
      "accepted", "running", "successful", "failed", "dismissed"};
  if (req.Query("status") && !kStatuses.count(f.status)) {
    errors.push_back(
        {"status", "'" + f.status.substr(0, 40) +
                       "' is not one of accepted, running, successful, failed, "
                       "dismissed"});
  }
  f.owner = req.Query("owner").value_or("");
  int64_t limit = 0, cursor = 0;
  QueryInt(req, "limit", 1, kMaxPageSize, kDefaultPageSize, &limit, &errors);
  QueryInt(req, "cursor", 1, INT64_MAX, 0, &cursor, &errors);
  if (!errors.empty()) return ValidationProblem(errors);
  f.limit =
      static_cast<int>(limit) + 1;  // one more tells whether a next page exists
  f.before_id = cursor;
  std::vector<store::StudyRow> rows;
  Status s = reads_->With(
      [&](store::StudyStore& st) { return st.ListStudies(f, &rows); });
  if (!s.ok()) return ServerError(s);
  Json list = Json::array();
  Json next = nullptr;
  for (size_t i = 0; i < rows.size() && i < static_cast<size_t>(limit); ++i) {
    list.push_back(StudyToJson(rows[i]));
  }
  if (rows.size() > static_cast<size_t>(limit)) {
    next = Link("/api/v1/studies",
                {{"status", f.status},
                 {"owner", f.owner},
                 {"limit", std::to_string(limit)},
                 {"cursor", std::to_string(rows[limit - 1].id)}});
  }
  return JsonResponse(200, {{"studies", list}, {"next", next}});
}

ApiResponse Handlers::GetStudy(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {})) return *bad;
  store::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  return JsonResponse(200, StudyToJson(row));
}

ApiResponse Handlers::DeleteStudy(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {"purge"})) return *bad;
  const std::string purge_text = req.Query("purge").value_or("false");
  if (purge_text != "true" && purge_text != "false") {
    return ValidationProblem(
        {{"purge", "'" + purge_text.substr(0, 40) + "' is not true or false"}});
  }
  store::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  if (row.owner != req.principal.user && !req.principal.admin) {
    return Problem(403, "study " + std::to_string(row.id) + " belongs to '" +
                            row.owner +
                            "'; only its owner or an admin may cancel it");
  }
  jobs::CancelResult result;
  Status s = service_->Cancel(row.id, purge_text == "true", &result);
  if (!s.ok()) return ServerError(s);
  if (result == jobs::CancelResult::kNotFound) {
    return Problem(404, "there is no study " + std::to_string(row.id));
  }
  if (result == jobs::CancelResult::kFinished) {
    return Problem(
        409, "study " + std::to_string(row.id) + " is already " + row.status +
                 "; nothing to cancel (?purge=true deletes its records)");
  }
  summaries_->Forget(row.id);
  std::optional<store::StudyRow> now;
  s = reads_->With(
      [&](store::StudyStore& st) { return st.GetStudy(row.id, &now); });
  if (!s.ok() || !now) return ServerError(s);
  return JsonResponse(200, StudyToJson(*now));
}

ApiResponse Handlers::Summary(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {})) return *bad;
  store::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  std::shared_ptr<const SummaryDoc> doc;
  Status s = summaries_->Get(row, &doc);
  if (!s.ok()) return ServerError(s);
  ApiResponse r;
  r.body = doc->body;
  r.SetHeader("ETag", doc->etag);
  return r;
}

ApiResponse Handlers::Iterations(ApiRequest& req) {
  return Records(req, false);
}
ApiResponse Handlers::Crashes(ApiRequest& req) { return Records(req, true); }

ApiResponse Handlers::Records(ApiRequest& req, bool crashes) {
  if (auto bad =
          CheckQuery(req, {"algorithm", "mpr", "limit", "cursor", "format"}))
    return *bad;
  store::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  StudyPlan plan;
  Status s = PlanFromRow(row, &plan);
  if (!s.ok()) return ServerError(s);
  std::vector<FieldError> errors;
  store::RecordFilter f;
  if (auto a = req.Query("algorithm")) {
    simcore::Algorithm alg;
    if (FindAlgorithm(plan, *a, &alg, &errors))
      f.algorithm = simcore::AlgorithmName(alg);
  }
  if (auto m = req.Query("mpr")) {
    int index = 0;
    if (FindMpr(plan, *m, &index, &errors)) f.mpr_index = index;
  }
  const std::string format = req.Query("format").value_or("json");
  if (format != "json" && format != "csv") {
    errors.push_back(
        {"format", "'" + format.substr(0, 40) + "' is not json or csv"});
  }
  const bool csv = format == "csv";
  int64_t limit = 0;
  QueryInt(req, "limit", 1, csv ? INT64_MAX : kMaxRecordPage,
           csv ? INT64_MAX : kDefaultRecordPage, &limit, &errors);
  if (auto c = req.Query("cursor")) {
    // "<algorithm>:<mpr_index>:<iteration>[:<car>]", as given in `next`.
    std::vector<std::string> parts;
    size_t start = 0;
    for (;;) {
      size_t pos = c->find(':', start);
      parts.push_back(
          c->substr(start, pos == std::string::npos ? pos : pos - start));
      if (pos == std::string::npos) break;
      start = pos + 1;
    }
    int64_t mi = 0, it = 0, car = 0;
    const bool ok = parts.size() == (crashes ? 4u : 3u) &&
                    simcore::ParseAlgorithm(parts[0]) &&
                    ParseInt(parts[1], &mi) && ParseInt(parts[2], &it) &&
                    (!crashes || ParseInt(parts[3], &car)) && mi >= 0 &&
                    it >= 0;
    if (!ok) {
      errors.push_back({"cursor", "'" + c->substr(0, 40) +
                                      "' is not a cursor of this list "
                                      "(use the 'next' link)"});
    } else {
      f.after_algorithm = parts[0];
      f.after_mpr_index = static_cast<int>(mi);
      f.after_iteration = it;
      f.after_car = static_cast<int>(car);
    }
  }
  if (!errors.empty()) return ValidationProblem(errors);

  const std::string base = "/api/v1/studies/" + std::to_string(row.id) +
                           (crashes ? "/crashes" : "/iterations");
  const int64_t study_id = row.id;
  if (csv) {
    ApiResponse r;
    r.content_type = "text/csv; charset=utf-8";
    r.SetHeader("Content-Disposition",
                "attachment; filename=\"study-" + std::to_string(study_id) +
                    (crashes ? "-crashes" : "-iterations") + ".csv\"");
    store::ReadPool* reads = reads_;
    r.stream = [reads, f, limit, crashes,
                study_id](const ChunkSink& sink) mutable {
      if (!sink(crashes ? "algorithm,mpr,mpr_index,iteration,car,time_s,impact_"
                          "speed_mps,"
                          "energy_loss_j,striker_type,struck_type\n"
                        : "algorithm,mpr,mpr_index,iteration,stream_seed,"
                          "layout,crashes,"
                          "energy_loss_j,min_gap_m,min_ttc_s,steps,contacts,"
                          "solver_solves,"
                          "solver_fallbacks,solver_evaluations\n")) {
        return false;
      }
      int64_t left = limit;
      constexpr int kPage = 2000;
      while (left > 0) {
        f.limit = static_cast<int>(std::min<int64_t>(kPage, left));
        std::string out;
        size_t n = 0;
        Status s;
        if (crashes) {
          std::vector<store::CrashRow> rows;
          s = reads->With([&](store::StudyStore& st) {
            return st.ListCrashes(study_id, f, &rows);
          });
          for (const auto& c : rows) {
            out += c.algorithm + "," + FormatNumber(c.mpr) + "," +
                   std::to_string(c.mpr_index) + "," +
                   std::to_string(c.iteration) + "," +
                   std::to_string(c.crash.car) + "," + Num(c.crash.time_s) +
                   "," + Num(c.crash.impact_speed_mps) + "," +
                   Num(c.crash.energy_loss_j) + "," +
                   simcore::VehicleTypeName(c.crash.striker_type) + "," +
                   simcore::VehicleTypeName(c.crash.struck_type) + "\n";
          }
          n = rows.size();
          if (n) {
            f.after_algorithm = rows.back().algorithm;
            f.after_mpr_index = rows.back().mpr_index;
            f.after_iteration = rows.back().iteration;
            f.after_car = rows.back().crash.car;
          }
        } else {
          std::vector<store::IterationRow> rows;
          s = reads->With([&](store::StudyStore& st) {
            return st.ListIterations(study_id, f, &rows);
          });
          for (const auto& r : rows) {
            const auto& x = r.record;
            out += r.algorithm + "," + FormatNumber(r.mpr) + "," +
                   std::to_string(r.mpr_index) + "," +
                   std::to_string(x.iteration) + "," +
                   std::to_string(x.stream_seed) + "," + x.layout + "," +
                   std::to_string(x.crashes) + "," + Num(x.energy_loss_j) +
                   "," + Num(x.min_gap_m) + "," + Num(x.min_ttc_s) + "," +
                   std::to_string(x.steps) + "," + std::to_string(x.contacts) +
                   "," + std::to_string(x.solver_solves) + "," +
                   std::to_string(x.solver_fallbacks) + "," +
                   std::to_string(x.solver_evaluations) + "\n";
          }
          n = rows.size();
          if (n) {
            f.after_algorithm = rows.back().algorithm;
            f.after_mpr_index = rows.back().mpr_index;
            f.after_iteration =
                static_cast<int64_t>(rows.back().record.iteration);
          }
        }
        if (!s.ok()) return false;
        if (!out.empty() && !sink(out)) return false;
        left -= static_cast<int64_t>(n);
        if (n < static_cast<size_t>(f.limit)) break;
      }
      return true;
    };
    return r;
  }

  f.limit = static_cast<int>(limit) + 1;
  Json list = Json::array();
  Json next = nullptr;
  std::string cursor;
  if (crashes) {
    std::vector<store::CrashRow> rows;
    s = reads_->With([&](store::StudyStore& st) {
      return st.ListCrashes(study_id, f, &rows);
    });
    if (!s.ok()) return ServerError(s);
    for (size_t i = 0; i < rows.size() && i < static_cast<size_t>(limit); ++i) {
      const auto& c = rows[i];
      list.push_back(
          {{"algorithm", c.algorithm},
           {"mpr", c.mpr},
           {"mpr_index", c.mpr_index},
           {"iteration", c.iteration},
           {"car", c.crash.car},
           {"time_s", JNum(c.crash.time_s)},
           {"impact_speed_mps", JNum(c.crash.impact_speed_mps)},
           {"energy_loss_j", JNum(c.crash.energy_loss_j)},
           {"striker_type", simcore::VehicleTypeName(c.crash.striker_type)},
           {"struck_type", simcore::VehicleTypeName(c.crash.struck_type)}});
    }
    if (rows.size() > static_cast<size_t>(limit)) {
      const auto& c = rows[limit - 1];
      cursor = c.algorithm + ":" + std::to_string(c.mpr_index) + ":" +
               std::to_string(c.iteration) + ":" + std::to_string(c.crash.car);
    }
  } else {
    std::vector<store::IterationRow> rows;
    s = reads_->With([&](store::StudyStore& st) {
      return st.ListIterations(study_id, f, &rows);
    });
    if (!s.ok()) return ServerError(s);
    for (size_t i = 0; i < rows.size() && i < static_cast<size_t>(limit); ++i) {
      const auto& r = rows[i];
      const auto& x = r.record;
      list.push_back({{"algorithm", r.algorithm},
                      {"mpr", r.mpr},
                      {"mpr_index", r.mpr_index},
                      {"iteration", x.iteration},
                      {"stream_seed", x.stream_seed},
                      {"layout", x.layout},
                      {"crashes", x.crashes},
                      {"energy_loss_j", JNum(x.energy_loss_j)},
                      {"min_gap_m", JNum(x.min_gap_m)},
                      {"min_ttc_s", JNum(x.min_ttc_s)},
                      {"steps", x.steps},
                      {"contacts", x.contacts},
                      {"solver_solves", x.solver_solves},
                      {"solver_fallbacks", x.solver_fallbacks},
                      {"solver_evaluations", x.solver_evaluations}});
    }
    if (rows.size() > static_cast<size_t>(limit)) {
      const auto& r = rows[limit - 1];
      cursor = r.algorithm + ":" + std::to_string(r.mpr_index) + ":" +
               std::to_string(r.record.iteration);
    }
  }
  if (!cursor.empty()) {
    next = Link(base, {{"algorithm", req.Query("algorithm").value_or("")},
                       {"mpr", req.Query("mpr").value_or("")},
                       {"limit", std::to_string(limit)},
                       {"cursor", cursor}});
  }
  return JsonResponse(
      200, {{crashes ? "crashes" : "iterations", list}, {"next", next}});
}

ApiResponse Handlers::Trajectory(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {"algorithm", "mpr", "iteration"}))
    return *bad;
  store::StudyRow row;
  if (auto err = LoadStudy(reads_, req, &row)) return *err;
  StudyPlan plan;
  Status s = PlanFromRow(row, &plan);
  if (!s.ok()) return ServerError(s);
  std::vector<FieldError> errors;
  simcore::Algorithm alg = plan.algorithms[0];
  int mpr_index = 0;
  int64_t iteration = 0;
  if (auto a = req.Query("algorithm")) {
    FindAlgorithm(plan, *a, &alg, &errors);
  } else {
    errors.push_back(
        {"algorithm", "is required (one of the study's algorithms)"});
  }
  if (auto m = req.Query("mpr")) {
    FindMpr(plan, *m, &mpr_index, &errors);
  } else {
    errors.push_back({"mpr", "is required (one of the study's MPRs)"});
  }
  if (!req.Query("iteration")) {
    errors.push_back({"iteration", "is required (an integer in [0, " +
                                       std::to_string(plan.iterations - 1) +
                                       "])"});
  } else {
    QueryInt(req, "iteration", 0, plan.iterations - 1, 0, &iteration, &errors);
  }
  if (!errors.empty()) return ValidationProblem(errors);

  const double mpr = plan.mprs[mpr_index];
  simcore::Simulator sim(plan.params);
  simcore::IterationRecord record;
  std::vector<simcore::TraceSample> trace;
  sim.Run(alg, mpr, static_cast<uint64_t>(plan.seed),
          static_cast<uint64_t>(iteration), &record, &trace);
  Json cars = Json::array();
  Json samples = Json::array();
  std::set<int> seen;
  for (const simcore::TraceSample& t : trace) {
    if (seen.insert(t.car).second) {
      cars.push_back(
          {{"car", t.car}, {"type", simcore::VehicleTypeName(t.type)}});
    }
    samples.push_back({{"t", JNum(t.t_s)},
                       {"car", t.car},
                       {"type", simcore::VehicleTypeName(t.type)},
                       {"x", JNum(t.x_m)},
                       {"v", JNum(t.v_mps)},
                       {"a", JNum(t.a_mps2)},
                       {"a_des", JNum(t.a_des_mps2)},
                       {"gap", JNum(t.gap_m)},
                       {"crash", t.crash}});
  }
  Json crash_list = Json::array();
  for (const simcore::CrashRecord& c : record.crash_records) {
    crash_list.push_back(
        {{"car", c.car},
         {"time_s", JNum(c.time_s)},
         {"impact_speed_mps", JNum(c.impact_speed_mps)},
         {"energy_loss_j", JNum(c.energy_loss_j)},
         {"striker_type", simcore::VehicleTypeName(c.striker_type)},
         {"struck_type", simcore::VehicleTypeName(c.struck_type)}});
  }
  Json doc = Json::object();
  doc["algorithm"] = simcore::AlgorithmName(alg);
  doc["mpr"] = mpr;
  doc["iteration"] = iteration;
  doc["stream_seed"] = record.stream_seed;
  doc["dt_s"] = plan.params.time.dt_s;
  doc["layout"] = record.layout;
  doc["steps"] = record.steps;
  doc["cars"] = std::move(cars);
  doc["samples"] = std::move(samples);
  doc["crashes"] = std::move(crash_list);
  return JsonResponse(200, doc);
}

}  // namespace platoonlab::api
