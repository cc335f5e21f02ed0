#include "api/study_resource.h"

#include <algorithm>
#include <ctime>

#include "simcore/param_registry.h"
#include "store/token_store.h"

namespace platoonlab::api {
namespace {

using nlohmann::json;

constexpr const char* kFields[] = {"name",       "algorithms", "mpr",
                                   "iterations", "seed",       "params"};

std::string Shown(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// An integer in [lo, hi]; false (error appended) otherwise.
bool ReadInteger(const json& v, const std::string& field, int64_t lo,
                 int64_t hi, int64_t* out, std::vector<FieldError>* errors) {
  const std::string range =
      "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!v.is_number_integer()) {
    errors->push_back(
        {field, Shown(v) + " is not an integer; valid range " + range});
    return false;
  }
  if (v.is_number_unsigned() &&
      v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) {
    errors->push_back(
        {field, Shown(v) + " is outside the valid range " + range});
    return false;
  }
  const int64_t x = v.get<int64_t>();
  if (x < lo || x > hi) {
    errors->push_back(
        {field, std::to_string(x) + " is outside the valid range " + range});
    return false;
  }
  *out = x;
  return true;
}

void ReadAlgorithms(const json& v, StudySpec* spec,
                    std::vector<FieldError>* errors) {
  if (!v.is_array() || v.empty()) {
    errors->push_back(
        {"algorithms",
         Shown(v) + " is not a non-empty list of names "
                    "(e.g. [\"SD\", \"DB\"]); valid: DB, SD, SMC, TKED"});
    return;
  }
  spec->algorithms.clear();
  for (const json& name : v) {
    if (!name.is_string()) {
      errors->push_back(
          {"algorithms", Shown(name) + " is not an algorithm name; valid: DB, "
                                       "SD, SMC, TKED"});
      return;
    }
    simcore::Algorithm a;
    Status s = CheckAlgorithmName(name.get<std::string>(), "algorithms", &a);
    if (!s.ok()) {
      errors->push_back({s.field(), s.message()});
      return;
    }
    if (std::find(spec->algorithms.begin(), spec->algorithms.end(), a) !=
        spec->algorithms.end()) {
      errors->push_back({"algorithms", "algorithm '" + name.get<std::string>() +
                                           "' is listed twice"});
      return;
    }
    spec->algorithms.push_back(a);
  }
}

void ReadMpr(const json& v, StudySpec* spec, std::vector<FieldError>* errors) {
  if (v.is_array()) {
    std::vector<double> mprs;
    for (const json& x : v) {
      if (!x.is_number()) {
        errors->push_back(
            {"mpr", Shown(x) + " is not a number; MPRs are in [0, 1]"});
        return;
      }
      mprs.push_back(x.get<double>());
    }
    Status s = CheckMprList(mprs, "mpr");
    if (!s.ok()) {
      errors->push_back({s.field(), s.message()});
      return;
    }
    spec->mprs = std::move(mprs);
    return;
  }
  if (!v.is_object()) {
    errors->push_back(
        {"mpr", Shown(v) +
                    " is neither {\"from\": 0, \"to\": 1, \"step\": 0.1} "
                    "nor a list of MPRs in [0, 1]"});
    return;
  }
  double range[3] = {0, 0, 0};
  const char* keys[3] = {"from", "to", "step"};
  bool ok = true;
  for (const auto& [key, value] : v.items()) {
    if (key != "from" && key != "to" && key != "step") {
      errors->push_back({"mpr." + key, "unknown field; valid: from, to, step"});
      ok = false;
    }
  }
  for (int i = 0; i < 3; ++i) {
    const std::string field = std::string("mpr.") + keys[i];
    if (!v.contains(keys[i])) {
      errors->push_back({field, "is required (a number in [0, 1])"});
      ok = false;
    } else if (!v[keys[i]].is_number()) {
      errors->push_back(
          {field, Shown(v[keys[i]]) + " is not a number in [0, 1]"});
      ok = false;
    } else {
      range[i] = v[keys[i]].get<double>();
    }
  }
  if (!ok) return;
  Status s = MprRange(range[0], range[1], range[2], "mpr", &spec->mprs);
  if (!s.ok()) errors->push_back({s.field(), s.message()});
}

}  // namespace

std::string NowUtc() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void ParseStudyRequest(const std::string& body, StudySpec* spec,
                       std::vector<FieldError>* errors) {
  json doc;
  try {
    doc = json::parse(body);
  } catch (const json::exception& e) {
    errors->push_back({"body", std::string("is not valid JSON: ") + e.what()});
    return;
  }
  if (!doc.is_object()) {
    errors->push_back({"body", Shown(doc) + " is not a JSON object"});
    return;
  }
  for (const auto& [key, value] : doc.items()) {
    if (std::find(std::begin(kFields), std::end(kFields), key) ==
        std::end(kFields)) {
      errors->push_back(
          {key,
           "unknown field; valid: name, algorithms, mpr, iterations, seed, "
           "params"});
    }
  }
  if (doc.contains("name")) {
    const json& v = doc["name"];
    if (!v.is_string()) {
      errors->push_back({"name", Shown(v) + " is not a string"});
    } else if (v.get<std::string>().size() > kMaxNameLength) {
      errors->push_back({"name", std::to_string(v.get<std::string>().size()) +
                                     " bytes; at most " +
                                     std::to_string(kMaxNameLength)});
    } else {
      spec->name = v.get<std::string>();
    }
  }
  if (!doc.contains("algorithms")) {
    errors->push_back({"algorithms",
                       "is required (e.g. [\"SD\", \"DB\"]); valid: DB, SD, "
                       "SMC, TKED"});
  } else {
    ReadAlgorithms(doc["algorithms"], spec, errors);
  }
  if (!doc.contains("mpr")) {
    errors->push_back(
        {"mpr",
         "is required: {\"from\": 0, \"to\": 1, \"step\": 0.1} or a list "
         "of MPRs in [0, 1]"});
  } else {
    ReadMpr(doc["mpr"], spec, errors);
  }
  if (!doc.contains("iterations")) {
    errors->push_back(
        {"iterations", "is required (an integer in [1, " +
                           std::to_string(kMaxIterationsPerPoint) + "])"});
  } else {
    ReadInteger(doc["iterations"], "iterations", 1, kMaxIterationsPerPoint,
                &spec->iterations, errors);
  }
  if (doc.contains("seed")) {
    ReadInteger(doc["seed"], "seed", 0, kMaxSeed, &spec->seed, errors);
  }
  if (doc.contains("params")) {
    simcore::Status s = ApplyParamsJson(doc["params"], "params", &spec->params);
    if (!s.ok()) {
      errors->push_back({s.field(), s.message()});
    } else {
      s = simcore::ValidateParams(spec->params);
      if (!s.ok()) errors->push_back({"params." + s.field(), s.message()});
    }
  }
}

std::string RequestHash(const StudySpec& spec) {
  Json j = Json::object();
  j["name"] = spec.name;
  Json algs = Json::array();
  for (auto a : spec.algorithms) algs.push_back(simcore::AlgorithmName(a));
  j["algorithms"] = algs;
  j["mpr"] = spec.mprs;
  j["iterations"] = spec.iterations;
  j["seed"] = spec.seed;
  j["config"] = ConfigToJson(spec.params);
  return store::Sha256Hex(j.dump());
}

store::StudyRow NewStudyRow(const StudySpec& spec, const std::string& owner,
                            const std::string& now) {
  store::StudyRow r;
  r.name = spec.name;
  r.owner = owner;
  r.status = "accepted";
  r.seed = spec.seed;
  Json algs = Json::array();
  for (auto a : spec.algorithms) algs.push_back(simcore::AlgorithmName(a));
  r.algorithms_json = algs.dump();
  r.mprs_json = Json(spec.mprs).dump();
  r.iterations = spec.iterations;
  r.config_json = ConfigToJson(spec.params).dump();
  r.iterations_total =
      spec.iterations *
      static_cast<int64_t>(spec.algorithms.size() * spec.mprs.size());
  r.created_at = now;
  return r;
}

Status PlanFromRow(const store::StudyRow& row, StudyPlan* out) {
  StudyPlan p;
  p.id = row.id;
  p.owner = row.owner;
  p.seed = row.seed;
  p.iterations = row.iterations;
  try {
    for (const auto& name : json::parse(row.algorithms_json)) {
      simcore::Algorithm a;
      Status s = CheckAlgorithmName(name.get<std::string>(), "algorithms", &a);
      if (!s.ok()) return s;
      p.algorithms.push_back(a);
    }
    for (const auto& m : json::parse(row.mprs_json))
      p.mprs.push_back(m.get<double>());
    Status s =
        ApplyParamsJson(json::parse(row.config_json), "config", &p.params);
    if (!s.ok()) return s;
  } catch (const json::exception& e) {
    return Status::InvalidArgument(
        "study", std::string("stored study is unreadable: ") + e.what());
  }
  *out = std::move(p);
  return Status::Ok();
}

Json StudyToJson(const store::StudyRow& r) {
  auto opt = [](const std::optional<std::string>& s) {
    return s ? Json(*s) : Json(nullptr);
  };
  Json j = Json::object();
  j["id"] = r.id;
  j["name"] = r.name;
  j["owner"] = r.owner;
  j["status"] = r.status;
  const int64_t total = r.iterations_total;
  j["progress"] =
      total > 0 ? static_cast<int>((100 * r.iterations_done) / total) : 0;
  j["iterations_done"] = r.iterations_done;
  j["iterations_total"] = total;
  j["created"] = r.created_at;
  j["started"] = opt(r.started_at);
  j["finished"] = opt(r.finished_at);
  j["seed"] = r.seed;
  j["algorithms"] = Json::parse(r.algorithms_json);
  j["mpr"] = Json::parse(r.mprs_json);
  j["iterations"] = r.iterations;
  j["config"] = Json::parse(r.config_json);
  j["error"] = opt(r.error);
  const std::string self = "/api/v1/studies/" + std::to_string(r.id);
  j["links"] = {{"self", self},
                {"summary", self + "/summary"},
                {"iterations", self + "/iterations"},
                {"crashes", self + "/crashes"}};
  return j;
}

}  // namespace platoonlab::api
