#include "api/study_resource.h"

#include <algorithm>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "simcore/param_registry.h"
#include "simcore/types.h"
#include "study/sensitivity.h"

namespace platoonlab::api {
namespace {

using nlohmann::json;
using study::CheckAlgorithmName;
using study::CheckMprList;
using study::kMaxIterationsPerPoint;
using study::kMaxSeed;
using study::MprRange;
using study::StudySpec;

constexpr const char* kFields[] = {"name",         "algorithms", "mpr",
                                   "iterations",   "seed",       "params",
                                   "lead_profile", "sweep",      "kind"};

// Never a dump of user data: a container is named by kind and size.
std::string Shown(const json& v) { return study::FlatExcerpt(v); }

// An integer in [lo, hi]; false (error appended) otherwise.
bool ReadInteger(const json& v, const std::string& field, int64_t lo,
                 int64_t hi, int64_t* out, std::vector<FieldError>* errors) {
  std::string range(1, '[');
  range += std::to_string(lo) + ", " + std::to_string(hi) + "]";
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

// "valid: DB, SD, ..." from the catalogue (simcore/catalogue.h).
std::string ValidAlgorithms() {
  std::string valid = "valid: ";
  bool first = true;
  for (simcore::Algorithm a : simcore::AllAlgorithms()) {
    if (!first) valid += ", ";
    valid += simcore::AlgorithmName(a);
    first = false;
  }
  return valid;
}

void ReadAlgorithms(const json& v, StudySpec* spec,
                    std::vector<FieldError>* errors) {
  if (!v.is_array() || v.empty()) {
    errors->push_back({"algorithms", Shown(v) +
                                         " is not a non-empty list of names "
                                         "(e.g. [\"SD\", \"DB\"]); " +
                                         ValidAlgorithms()});
    return;
  }
  spec->algorithms.clear();
  for (const json& name : v) {
    if (!name.is_string()) {
      errors->push_back(
          {"algorithms",
           Shown(name) + " is not an algorithm name; " + ValidAlgorithms()});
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
      errors->push_back(
          {"mpr." + key.substr(0, 64) + (key.size() > 64 ? "..." : ""),
           "unknown field; valid: from, to, step"});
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

// The study's configuration: the defaults for its algorithms
// (study::StudyDefaults: a study without TKED keeps the solver it never calls,
// lbfgs, so that its configuration and request hash read as before newton was
// the default), then "params" and "lead_profile", then, under kCheck, the whole
// validated (also when neither is given, if `validate_defaults`) with the ICV
// positions checked against the MPRs. False when any of it failed (each failure
// in `errors`, named as the request names it).
bool ReadParams(const json& doc, study::ParamRanges ranges,
                bool validate_defaults, StudySpec* spec,
                std::vector<FieldError>* errors) {
  spec->params = study::StudyDefaults(spec->algorithms);
  bool ok = true;
  if (doc.contains("params")) {
    Status s =
        study::ApplyParamsJson(doc["params"], "params", &spec->params, ranges);
    if (!s.ok()) {
      errors->push_back({s.field(), s.message()});
      ok = false;
    }
  }
  if (doc.contains(study::kLeadProfileKey)) {
    Status s = study::ApplyLeadProfileJson(
        doc[study::kLeadProfileKey], study::kLeadProfileKey, &spec->params);
    if (!s.ok()) {
      errors->push_back({s.field(), s.message()});
      ok = false;
    }
  }
  const bool given =
      doc.contains("params") || doc.contains(study::kLeadProfileKey);
  if (!ok || ranges != study::ParamRanges::kCheck ||
      !(given || validate_defaults)) {
    return ok;
  }
  Status s = simcore::ValidateParams(spec->params);
  if (!s.ok()) {
    // The profile is a field of the request, the rest are params.
    const bool top = s.field().starts_with(study::kLeadProfileKey);
    errors->push_back({top ? s.field() : "params." + s.field(), s.message()});
    return false;
  }
  if (!spec->mprs.empty()) {
    s = study::CheckIcvPositions(spec->params, spec->mprs);
    if (!s.ok()) {
      errors->push_back({"params." + s.field(), s.message()});
      return false;
    }
  }
  return true;
}

// ---- sensitivity studies (kind "sensitivity", study/sensitivity.h) ----

constexpr const char* kSensitivityFields[] = {
    "kind", "name", "algorithm", "mpr",         "iterations",
    "seed", "keys", "params",    "lead_profile"};

// {"kind": "sensitivity", "algorithm", "mpr", "iterations", "seed", "keys",
// "params", "lead_profile"}: one algorithm at one MPR, the keys' steps as a
// one-at-a-time sweep over the base configuration.
void ParseSensitivityRequest(const json& doc, StudySpec* spec,
                             std::vector<FieldError>* errors,
                             study::ParamRanges ranges) {
  for (const auto& [key, value] : doc.items()) {
    if (std::find(std::begin(kSensitivityFields), std::end(kSensitivityFields),
                  key) == std::end(kSensitivityFields)) {
      std::string field = key.substr(0, 64);
      if (field.size() < key.size()) field += "...";
      errors->push_back({key.empty() ? "body" : field,
                         "unknown field of a sensitivity study; valid: kind, "
                         "name, algorithm, mpr, iterations, seed, keys, "
                         "params, lead_profile"});
    }
  }
  if (doc.contains("name")) {
    const json& v = doc["name"];
    if (!v.is_string() || v.get<std::string>().size() > kMaxNameLength) {
      errors->push_back({"name", Shown(v) + " is not a string of at most " +
                                     std::to_string(kMaxNameLength) +
                                     " bytes"});
    } else {
      spec->name = v.get<std::string>();
    }
  }
  const json alg = doc.value("algorithm", json("SD"));
  if (!alg.is_string()) {
    errors->push_back({"algorithm", Shown(alg) + " is not an algorithm name; " +
                                        ValidAlgorithms()});
  } else {
    simcore::Algorithm a;
    Status s = CheckAlgorithmName(alg.get<std::string>(), "algorithm", &a);
    if (!s.ok())
      errors->push_back({s.field(), s.message()});
    else
      spec->algorithms = {a};
  }
  const json mpr = doc.value("mpr", json(0.5));
  if (!mpr.is_number()) {
    errors->push_back(
        {"mpr", Shown(mpr) + " is not a number; one MPR in [0, 1]"});
  } else {
    Status s = CheckMprList({mpr.get<double>()}, "mpr");
    if (!s.ok())
      errors->push_back({s.field(), s.message()});
    else
      spec->mprs = {mpr.get<double>()};
  }
  spec->iterations = 1000;
  if (doc.contains("iterations")) {
    ReadInteger(doc["iterations"], "iterations", 2, kMaxIterationsPerPoint,
                &spec->iterations, errors);
  }
  if (doc.contains("seed")) {
    ReadInteger(doc["seed"], "seed", 0, kMaxSeed, &spec->seed, errors);
  }
  // As a grid study's: the CLI's `sensitivity` starts from the same defaults.
  const bool params_ok =
      ReadParams(doc, ranges, /*validate_defaults=*/true, spec, errors);
  std::vector<std::string> names;
  if (doc.contains("keys")) {
    const json& v = doc["keys"];
    if (v.is_string() && v.get<std::string>() == "all") {
      names = {"all"};
    } else if (!v.is_array() || v.empty()) {
      errors->push_back({"keys", Shown(v) +
                                     " is not \"all\" or a non-empty list of "
                                     "numeric parameters' keys"});
      return;
    } else {
      for (size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_string()) {
          errors->push_back({"keys[" + std::to_string(i) + "]",
                             Shown(v[i]) + " is not a parameter's key"});
          return;
        }
        names.push_back(v[i].get<std::string>());
      }
    }
  }
  std::vector<const simcore::ParamInfo*> keys;
  Status s = study::ResolveSensitivityKeys(
      names, "keys", names.size() != 1 || names[0] != "all", &keys);
  if (!s.ok()) {
    errors->push_back({s.field(), s.message()});
    return;
  }
  // "all": every real and integer parameter (a list key is text).
  const bool all = names.size() == 1 && names[0] == "all";
  if (all) {
    std::erase_if(keys, [](const simcore::ParamInfo* info) {
      return info->kind == simcore::ParamKind::kList;
    });
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    if (keys[i]->kind == simcore::ParamKind::kList) {
      errors->push_back({"keys[" + std::to_string(i) + "]",
                         "'" + keys[i]->key + "' is a list, not a number"});
      return;
    }
  }
  if (!params_ok || !errors->empty()) return;
  spec->sweep =
      study::SensitivitySweep(study::PlanSensitivity(spec->params, keys));
}
}  // namespace

void ParseStudyRequest(const std::string& body, StudySpec* spec,
                       std::vector<FieldError>* errors,
                       study::ParamRanges ranges) {
  // The nesting is bounded before the parser (or anything else) walks it.
  Status depth = study::CheckJsonDepth(body, study::kMaxJsonDepth, "body");
  if (!depth.ok()) {
    errors->push_back({depth.field(), depth.message()});
    return;
  }
  json doc;
  try {
    doc = json::parse(body);
  } catch (const json::parse_error& e) {
    // nlohmann's message quotes the last token read, which may be long.
    std::string what = e.what();
    if (what.size() > 160) what = what.substr(0, 157) + "...";
    errors->push_back({"body", "is not valid JSON: " + what});
    return;
  } catch (const json::exception& e) {
    errors->push_back({"body", "is not valid JSON (at byte " +
                                   std::to_string(body.size()) + ")"});
    return;
  }
  if (!doc.is_object()) {
    errors->push_back({"body", Shown(doc) + " is not a JSON object"});
    return;
  }
  if (doc.contains("kind")) {
    const json& kind = doc["kind"];
    if (kind == json(study::kSensitivityKind)) {
      ParseSensitivityRequest(doc, spec, errors, ranges);
      return;
    }
    if (kind != json("grid")) {
      errors->push_back({"kind", Shown(kind) +
                                     " is not a study kind; valid: grid (the "
                                     "default), sensitivity"});
      return;
    }
  }
  for (const auto& [key, value] : doc.items()) {
    if (std::find(std::begin(kFields), std::end(kFields), key) ==
        std::end(kFields)) {
      // The client's name, cut short; an empty one names the body.
      std::string field = key.substr(0, 64);
      if (field.size() < key.size()) field += "...";
      errors->push_back(
          {key.empty() ? "body" : field,
           std::string(key.empty() ? "has a member with an empty name; "
                                   : "unknown field; ") +
               "valid: name, algorithms, mpr, iterations, seed, params, "
               "lead_profile, sweep, kind"});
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
    errors->push_back({"algorithms", "is required (e.g. [\"SD\", \"DB\"]); " +
                                         ValidAlgorithms()});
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
  ReadParams(doc, ranges, /*validate_defaults=*/false, spec, errors);
  if (doc.contains("sweep")) {
    simcore::Status s = study::SweepFromRequestJson(doc["sweep"], &spec->sweep);
    if (s.ok() && errors->empty())
      s = study::CheckSweep(spec->sweep, spec->params, "sweep");
    if (!s.ok()) errors->push_back({s.field(), s.message()});
  }
}

namespace {

// A study's stored JSON texts (algorithms, MPRs, config, sweep), parsed. They
// do not change once stored, and parsing them took most of a poll's
// GET /studies/{id}: the last few hundred studies' are kept (checked against
// the row's texts, so a changed one is parsed again).
struct ParsedTexts {
  std::string algorithms, mprs, config, sweep;
  Json algorithms_json, mprs_json, config_json, sweep_json;
};

std::shared_ptr<const ParsedTexts> Parsed(const study::StudyRow& r) {
  static std::mutex mu;
  static std::unordered_map<int64_t, std::shared_ptr<const ParsedTexts>> kept;
  {
    std::lock_guard<std::mutex> lock(mu);
    auto it = kept.find(r.id);
    if (it != kept.end() && it->second->algorithms == r.algorithms_json &&
        it->second->mprs == r.mprs_json &&
        it->second->config == r.config_json &&
        it->second->sweep == r.sweep_json)
      return it->second;
  }
  auto p = std::make_shared<ParsedTexts>();
  p->algorithms = r.algorithms_json;
  p->mprs = r.mprs_json;
  p->config = r.config_json;
  p->sweep = r.sweep_json;
  p->algorithms_json = Json::parse(r.algorithms_json);
  p->mprs_json = Json::parse(r.mprs_json);
  p->config_json = Json::parse(r.config_json);
  if (!r.sweep_json.empty()) p->sweep_json = Json::parse(r.sweep_json);
  std::lock_guard<std::mutex> lock(mu);
  if (kept.size() >= 256) kept.clear();
  kept[r.id] = p;
  return p;
}

}  // namespace

Json StudyToJson(const study::StudyRow& r) {
  const std::shared_ptr<const ParsedTexts> parsed = Parsed(r);
  auto opt = [](const std::optional<std::string>& s) {
    return s ? Json(*s) : Json(nullptr);
  };
  Json j = Json::object();
  j["id"] = r.id;
  j["name"] = r.name;
  j["owner"] = r.owner;
  j["status"] = study::Name(r.status);
  const int64_t total = r.iterations_total;
  j["progress"] =
      total > 0 ? static_cast<int>((100 * r.iterations_done) / total) : 0;
  j["iterations_done"] = r.iterations_done;
  j["iterations_total"] = total;
  j["created"] = r.created_at;
  j["started"] = opt(r.started_at);
  j["finished"] = opt(r.finished_at);
  j["seed"] = r.seed;
  j["algorithms"] = parsed->algorithms_json;
  j["mpr"] = parsed->mprs_json;
  j["iterations"] = r.iterations;
  j["config"] = parsed->config_json;
  // Only a sweep study has one (a study without reads as before).
  if (!r.sweep_json.empty()) j["sweep"] = parsed->sweep_json;
  // A sensitivity study says so (a grid study has no "kind").
  const bool sensitivity = !r.sweep_json.empty() && j["sweep"].is_array() &&
                           !j["sweep"].empty() &&
                           j["sweep"][0].value("one_at_a_time", false);
  if (sensitivity) j["kind"] = study::kSensitivityKind;
  j["error"] = opt(r.error);
  const std::string self = "/api/v1/studies/" + std::to_string(r.id);
  j["links"] = {{"self", self},
                {"summary", self + "/summary"},
                {"iterations", self + "/iterations"},
                {"crashes", self + "/crashes"}};
  if (sensitivity) j["links"]["sensitivity"] = self + "/sensitivity";
  return j;
}

}  // namespace platoonlab::api
