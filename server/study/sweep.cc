#include "study/sweep.h"

#include <algorithm>
#include <cmath>

#include "simcore/format.h"
#include "simcore/param_registry.h"
#include "study/points.h"
#include "study/text.h"

namespace platoonlab::study {
namespace {

using simcore::FormatNumber;
using simcore::Status;

Status Bad(std::string_view field, std::string message) {
  return Status::InvalidArgument(std::string(field), std::move(message));
}

// 'text' (an excerpt), built by appending (GCC 12 warns, wrongly, of
// "'" + std::string&&).
std::string Quoted(std::string_view text) {
  std::string out(1, '\'');
  out += Excerpt(text);
  out += '\'';
  return out;
}

double Tidy(double v) { return std::round(v * 1e12) / 1e12; }

// A numeric parameter of the registry, or the error naming the key.
Status NumericParam(std::string_view key, std::string_view field,
                    const simcore::ParamInfo** out) {
  if (key == "mpr") {
    return Bad(field,
               "'mpr' is every study's own axis (the mpr field); sweep "
               "another parameter");
  }
  const simcore::ParamInfo* info = simcore::FindParam(key);
  if (!info) {
    return Bad(field, "unknown parameter " + Quoted(key) +
                          " (platoonlab params lists every key)");
  }
  if (info->kind == simcore::ParamKind::kChoice) {
    return Bad(field, "'" + info->key + "' is a choice (" + info->RangeText() +
                          "), not a number; only numeric parameters sweep");
  }
  *out = info;
  return Status::Ok();
}

}  // namespace

Status SweepRange(std::string_view key, double from, double to, double step,
                  std::string_view field, SweepAxis* out) {
  const std::string f(field);
  const simcore::ParamInfo* info = nullptr;
  Status s = NumericParam(key, f + ".key", &info);
  if (!s.ok()) return s;
  if (!(step > 0.0) || !std::isfinite(step)) {
    return Bad(f + ".step", FormatNumber(step) + " must be above 0 (sweep of " +
                                info->key + ")");
  }
  if (to < from) {
    return Bad(f + ".to", FormatNumber(to) +
                              " is below from = " + FormatNumber(from) +
                              " (sweep of " + info->key + ")");
  }
  const double count = std::floor((to - from) / step + 1e-9);
  if (!(count + 1 <= static_cast<double>(kMaxSweepValues))) {
    return Bad(f + ".step", FormatNumber(step) + " from " + FormatNumber(from) +
                                " to " + FormatNumber(to) + " gives " +
                                FormatNumber(count + 1) + " values of " +
                                info->key + "; at most " +
                                std::to_string(kMaxSweepValues) + " per sweep");
  }
  out->key = info->key;
  out->values.clear();
  for (int i = 0; i <= static_cast<int>(count); ++i)
    out->values.push_back(Tidy(from + i * step));
  return Status::Ok();
}

Status ParseSweepText(std::string_view text, std::string_view field,
                      SweepAxis* out) {
  const size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return Bad(field, Quoted(text) +
                          " is not KEY=from:to:step or KEY=v1,v2,... (e.g. "
                          "hv.reaction_time_s.mean=0.8:1.6:0.2)");
  }
  const std::string_view key = text.substr(0, eq), rest = text.substr(eq + 1);
  const simcore::ParamInfo* info = nullptr;
  Status s = NumericParam(key, field, &info);
  if (!s.ok()) return s;
  if (rest.find(':') != std::string_view::npos) {
    auto parts = SplitAt(rest, ':');
    double v[3];
    if (parts.size() != 3 || !ParseFiniteDouble(parts[0], &v[0]) ||
        !ParseFiniteDouble(parts[1], &v[1]) ||
        !ParseFiniteDouble(parts[2], &v[2])) {
      return Bad(field, Quoted(rest) + " (sweep of " + info->key +
                            ") is not from:to:step or a list v1,v2,...");
    }
    return SweepRange(key, v[0], v[1], v[2], field, out);
  }
  out->key = info->key;
  out->values.clear();
  for (std::string_view part : SplitAt(rest, ',')) {
    double v;
    if (!ParseFiniteDouble(part, &v)) {
      return Bad(field, Quoted(part) + " (sweep of " + info->key +
                            ") is not a number");
    }
    out->values.push_back(v);
  }
  return Status::Ok();
}

bool SweepKeyIsInteger(std::string_view key) {
  const simcore::ParamInfo* info = simcore::FindParam(key);
  return info && info->kind == simcore::ParamKind::kInteger;
}

bool OneAtATime(const std::vector<SweepAxis>& sweep) {
  return !sweep.empty() && sweep[0].one_at_a_time;
}

int64_t SweepPoints(const std::vector<SweepAxis>& sweep) {
  int64_t n = 1;
  if (OneAtATime(sweep)) {
    for (const SweepAxis& a : sweep)
      n += std::max<int64_t>(0, static_cast<int64_t>(a.values.size()) - 1);
    return n;
  }
  for (const SweepAxis& a : sweep) n *= static_cast<int64_t>(a.values.size());
  return n;
}

int SweepValueIndex(const std::vector<SweepAxis>& sweep, int64_t sweep_index,
                    size_t axis) {
  if (OneAtATime(sweep)) {
    // Point 0 is the base; then axis 0's values 1.., axis 1's, ...
    int64_t rest = sweep_index - 1;
    for (size_t k = 0; k < sweep.size() && rest >= 0; ++k) {
      const int64_t moves = std::max<int64_t>(
          0, static_cast<int64_t>(sweep[k].values.size()) - 1);
      if (rest < moves) return k == axis ? static_cast<int>(rest + 1) : 0;
      rest -= moves;
    }
    return 0;
  }
  for (size_t k = sweep.size(); k-- > 0;) {
    const int64_t n = static_cast<int64_t>(sweep[k].values.size());
    if (k == axis) return static_cast<int>(sweep_index % n);
    sweep_index /= n;
  }
  return 0;
}

std::vector<std::pair<std::string, double>> SweepValuesAt(
    const std::vector<SweepAxis>& sweep, int64_t sweep_index) {
  std::vector<std::pair<std::string, double>> out(sweep.size());
  for (size_t k = 0; k < sweep.size(); ++k) {
    out[k] = {sweep[k].key, sweep[k].values[static_cast<size_t>(
                                SweepValueIndex(sweep, sweep_index, k))]};
  }
  return out;
}

simcore::Params ParamsAtSweepPoint(const simcore::Params& base,
                                   const std::vector<SweepAxis>& sweep,
                                   int64_t sweep_index) {
  simcore::Params p = base;
  const std::vector<std::pair<std::string, double>> values =
      SweepValuesAt(sweep, sweep_index);
  for (size_t k = 0; k < values.size(); ++k) {
    // One at a time: only the moved axis is set (the others are at base).
    if (OneAtATime(sweep) && SweepValueIndex(sweep, sweep_index, k) == 0)
      continue;
    const simcore::ParamInfo* info = simcore::FindParam(values[k].first);
    if (info) info->set(p, values[k].second);
  }
  return p;
}

Status CheckSweep(const std::vector<SweepAxis>& sweep,
                  const simcore::Params& base, std::string_view field) {
  const std::string f(field);
  if (sweep.size() > kMaxSweeps) {
    return Bad(f, std::to_string(sweep.size()) + " sweeps; at most " +
                      std::to_string(kMaxSweeps));
  }
  for (size_t k = 0; k < sweep.size(); ++k) {
    const SweepAxis& a = sweep[k];
    const std::string fk = f + "[" + std::to_string(k) + "]";
    const simcore::ParamInfo* info = nullptr;
    Status s = NumericParam(a.key, fk + ".key", &info);
    if (!s.ok()) return s;
    for (size_t j = 0; j < k; ++j) {
      if (sweep[j].key == a.key) {
        return Bad(fk + ".key", "'" + a.key + "' is swept twice (" + f + "[" +
                                    std::to_string(j) + "] and " + fk + ")");
      }
    }
    if (a.values.empty())
      return Bad(fk, "needs at least one value of " + a.key);
    if (a.values.size() > kMaxSweepValues) {
      return Bad(fk, std::to_string(a.values.size()) + " values of " + a.key +
                         "; at most " + std::to_string(kMaxSweepValues) +
                         " per sweep");
    }
    for (double v : a.values) {
      simcore::Params p = base;
      s = simcore::SetParamValue(p, *info, v);
      if (!s.ok()) return Bad(fk, s.field() + ": " + s.message());
    }
    s = CheckDistinctPoints(a.values, fk + " (" + a.key + ")");
    if (!s.ok()) return s;
  }
  const int64_t points = SweepPoints(sweep);
  if (points > kMaxSweepPoints) {
    return Bad(f, std::to_string(points) + " sweep points; at most " +
                      std::to_string(kMaxSweepPoints));
  }
  // Every sweep point a valid configuration (the relations between fields:
  // a swept minimum above its maximum, dt against tau, ...).
  for (int64_t i = 0; i < points && !sweep.empty(); ++i) {
    Status s = simcore::ValidateParams(ParamsAtSweepPoint(base, sweep, i));
    if (!s.ok()) {
      std::string at;
      for (const auto& [key, value] : SweepValuesAt(sweep, i))
        at += (at.empty() ? "" : ", ") + key + "=" + FormatNumber(value);
      return Bad(f, "the sweep point " + at +
                        " is not a valid configuration: " + s.field() + ": " +
                        s.message());
    }
  }
  return Status::Ok();
}

int64_t FindSweepPoint(
    const std::vector<SweepAxis>& sweep,
    const std::vector<std::pair<std::string, double>>& wanted) {
  if (wanted.size() != sweep.size()) return -1;
  std::vector<int> found(sweep.size(), -1);
  int64_t index = 0;
  for (size_t k = 0; k < sweep.size(); ++k) {
    for (const auto& [key, value] : wanted) {
      if (key == sweep[k].key) found[k] = FindPoint(sweep[k].values, value);
    }
    if (found[k] < 0) return -1;
    index = index * static_cast<int64_t>(sweep[k].values.size()) + found[k];
  }
  if (!OneAtATime(sweep)) return index;
  for (int64_t i = 0; i < SweepPoints(sweep); ++i) {
    bool match = true;
    for (size_t k = 0; k < sweep.size() && match; ++k)
      match = SweepValueIndex(sweep, i, k) == found[k];
    if (match) return i;
  }
  return -1;
}

}  // namespace platoonlab::study
