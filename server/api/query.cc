#include "api/query.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "simcore/format.h"
#include "study/points.h"

namespace platoonlab::api {
namespace {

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

}  // namespace

std::string Quote(const std::string& text) {
  std::string out(1, '\'');
  out.append(text, 0, 40);
  out += '\'';
  return out;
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
    errors->push_back({name, Quote(*v) + " is not an integer in [" +
                                 std::to_string(lo) + ", " +
                                 std::to_string(hi) + "]"});
    return false;
  }
  *out = x;
  return true;
}

std::optional<ApiResponse> LoadStudy(store::ReadPool* reads,
                                     const ApiRequest& req,
                                     study::StudyRow* row) {
  int64_t id = 0;
  const std::string& text = req.path_params.at(0);
  if (!ParseInt(text, &id) || id < 1) {
    return ValidationProblem(
        {{"id", Quote(text) + " is not a study id (a positive integer)"}});
  }
  std::optional<study::StudyRow> found;
  Status s = reads->With(
      [&](store::StudyStore& st) { return st.GetStudy(id, &found); });
  if (!s.ok()) return StatusProblem(s);
  if (!found) return Problem(404, "there is no study " + std::to_string(id));
  *row = std::move(*found);
  return std::nullopt;
}

std::optional<ApiResponse> LoadStudyPlan(store::ReadPool* reads,
                                         const ApiRequest& req,
                                         study::StudyRow* row,
                                         study::StudyPlan* plan) {
  if (auto err = LoadStudy(reads, req, row)) return err;
  Status s = study::PlanFromRow(*row, plan);
  if (!s.ok()) return StatusProblem(s);
  return std::nullopt;
}

bool FindMpr(const study::StudyPlan& plan, const std::string& text, int* index,
             std::vector<FieldError>* errors) {
  double v = 0;
  std::string valid;
  for (double m : plan.mprs)
    valid += (valid.empty() ? "" : ", ") + simcore::FormatNumber(m);
  if (ParseReal(text, &v)) {
    const int found = study::FindPoint(plan.mprs, v);
    if (found >= 0) {
      *index = found;
      return true;
    }
  }
  errors->push_back(
      {"mpr", Quote(text) + " is not an MPR of this study; valid: " + valid});
  return false;
}

std::set<std::string> SweepQueryNames(const ApiRequest& req) {
  std::set<std::string> out;
  for (const auto& [k, v] : req.query) {
    if (k.rfind(kSweepQueryPrefix, 0) == 0) out.insert(k);
  }
  return out;
}

bool FindGridPoints(const study::StudyPlan& plan, const ApiRequest& req,
                    std::vector<int>* out, bool* filtered,
                    std::vector<FieldError>* errors) {
  out->clear();
  *filtered = false;
  const size_t before = errors->size();
  int mpr_index = -1;
  if (auto m = req.Query("mpr")) {
    *filtered = true;
    FindMpr(plan, *m, &mpr_index, errors);
  }
  // Per sweep: the index of its value asked for, or -1 (any).
  std::vector<int> wanted(plan.sweep.size(), -1);
  for (const std::string& name : SweepQueryNames(req)) {
    *filtered = true;
    const std::string key = name.substr(std::string(kSweepQueryPrefix).size());
    size_t k = 0;
    while (k < plan.sweep.size() && plan.sweep[k].key != key) ++k;
    if (k == plan.sweep.size()) {
      std::string valid;
      for (const study::SweepAxis& a : plan.sweep)
        valid += (valid.empty() ? "" : ", ") + (kSweepQueryPrefix + a.key);
      errors->push_back(
          {name, "this study does not sweep " + Quote(key) +
                     "; valid: " + (valid.empty() ? "none" : valid)});
      continue;
    }
    const std::string text = req.Query(name).value_or("");
    double v = 0;
    const int found =
        ParseReal(text, &v) ? study::FindPoint(plan.sweep[k].values, v) : -1;
    if (found < 0) {
      std::string valid;
      for (double x : plan.sweep[k].values)
        valid += (valid.empty() ? "" : ", ") + simcore::FormatNumber(x);
      errors->push_back({name, Quote(text) + " is not a value of " + key +
                                   " in this study; valid: " + valid});
      continue;
    }
    wanted[k] = found;
  }
  if (errors->size() > before || !*filtered) return errors->size() == before;
  const int n_mprs = static_cast<int>(plan.mprs.size());
  for (int g = 0; g < plan.grid_points(); ++g) {
    if (mpr_index >= 0 && g % n_mprs != mpr_index) continue;
    const int64_t s = plan.sweep_index_of(g);
    bool match = true;
    for (size_t k = 0; k < plan.sweep.size(); ++k) {
      if (wanted[k] >= 0 &&
          study::SweepValueIndex(plan.sweep, s, k) != wanted[k])
        match = false;
    }
    if (match) out->push_back(g);
  }
  return true;
}

Json SweepValuesJson(const study::StudyPlan& plan, int grid) {
  if (plan.sweep.empty()) return nullptr;
  Json j = Json::object();
  for (const auto& [key, value] : plan.sweep_values_at(grid))
    j[key] = study::SweepValueJson(key, value);
  return j;
}

bool FindAlgorithm(const study::StudyPlan& plan, const std::string& text,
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
       Quote(text) + " is not an algorithm of this study; valid: " + valid});
  return false;
}

std::string CursorOf(const store::IterationRow& r) {
  return r.algorithm + ":" + std::to_string(r.mpr_index) + ":" +
         std::to_string(r.record.iteration);
}

std::string CursorOf(const store::CrashRow& c) {
  return c.algorithm + ":" + std::to_string(c.mpr_index) + ":" +
         std::to_string(c.iteration) + ":" + std::to_string(c.crash.car);
}

void AdvanceCursor(const store::IterationRow& r, store::RecordFilter* f) {
  f->after_algorithm = r.algorithm;
  f->after_mpr_index = r.mpr_index;
  f->after_iteration = static_cast<int64_t>(r.record.iteration);
}

void AdvanceCursor(const store::CrashRow& c, store::RecordFilter* f) {
  f->after_algorithm = c.algorithm;
  f->after_mpr_index = c.mpr_index;
  f->after_iteration = c.iteration;
  f->after_car = c.crash.car;
}

bool ParseCursor(const std::string& text, bool crashes, store::RecordFilter* f,
                 std::vector<FieldError>* errors) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    size_t pos = text.find(':', start);
    parts.push_back(
        text.substr(start, pos == std::string::npos ? pos : pos - start));
    if (pos == std::string::npos) break;
    start = pos + 1;
  }
  int64_t mi = 0, it = 0, car = 0;
  const bool ok = parts.size() == (crashes ? 4u : 3u) &&
                  simcore::ParseAlgorithm(parts[0]) &&
                  ParseInt(parts[1], &mi) && ParseInt(parts[2], &it) &&
                  (!crashes || ParseInt(parts[3], &car)) && mi >= 0 &&
                  mi <= INT32_MAX && it >= 0 && car >= 0 && car <= INT32_MAX;
  if (!ok) {
    errors->push_back({"cursor", Quote(text) + " is not a cursor of this list "
                                               "(use the 'next' link)"});
    return false;
  }
  f->after_algorithm = parts[0];
  f->after_mpr_index = static_cast<int>(mi);
  f->after_iteration = it;
  f->after_car = static_cast<int>(car);
  return true;
}

}  // namespace platoonlab::api
