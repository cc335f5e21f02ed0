#include "study/sensitivity.h"

#include <algorithm>
#include <cmath>

#include "study/build_info.h"

namespace platoonlab::study {
namespace {

using simcore::ParamInfo;
using simcore::ParamKind;
using simcore::Status;

bool InRange(const ParamInfo& info, double v) {
  return (info.min_exclusive ? v > info.min : v >= info.min) &&
         (info.max_exclusive ? v < info.max : v <= info.max);
}

double Delta(const ParamInfo& info, double base) {
  double delta =
      info.kind == ParamKind::kInteger ? 1.0 : kRelativeStep * std::fabs(base);
  if (delta == 0) delta = kRelativeStep * (info.max - info.min);
  return delta;
}

std::string Note(const ParamInfo& info, double base, bool has_down,
                 bool has_up) {
  if (has_down && has_up) return "";
  if (!has_down && !has_up)
    return "not moved: both steps leave the range " + info.RangeText();
  const bool down_missing = !has_down;
  return "one-sided: " + std::string(down_missing ? "down" : "up") + " (" +
         info.FormatValue(base + (down_missing ? -1 : 1) * Delta(info, base)) +
         ") is outside the range " + info.RangeText() +
         " or invalid with the rest";
}

Json EstimateJson(const paired::Estimate& e) {
  if (!e.defined || e.n == 0) {
    return {
        {"difference", nullptr}, {"ci95", nullptr}, {"p", nullptr}, {"n", e.n}};
  }
  const paired::Interval ci = paired::NormalInterval(e.estimate, e.se);
  return {{"difference", e.estimate},
          {"ci95", Json::array({ci.lo, ci.hi})},
          {"p", paired::TwoSidedP(e.estimate, e.se)},
          {"n", e.n}};
}

paired::Series Prefix(const paired::Series& s, size_t n) {
  return paired::Series(s.begin(), s.begin() + static_cast<ptrdiff_t>(n));
}

}  // namespace

std::vector<std::string> DefaultSensitivityKeys() {
  return {"hv.reaction_time_s.mean",
          "hv.sensitivity_per_s.mean",
          "vehicle.max_decel_mps2.mean",
          "platoon.headway.mean",
          "kinematics.tau_s",
          "icv.comm_delay_steps",
          "sd.time_headway_s"};
}

Status ResolveSensitivityKeys(const std::vector<std::string>& names,
                              std::string_view field, bool indexed,
                              std::vector<const ParamInfo*>* out) {
  out->clear();
  std::vector<std::string> list = names;
  if (list.empty()) {
    list = DefaultSensitivityKeys();
  } else if (list.size() == 1 && list[0] == "all") {
    list.clear();
    for (const ParamInfo& info : simcore::ParamRegistry()) {
      if (info.kind != ParamKind::kChoice) list.push_back(info.key);
    }
  }
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string& k = list[i];
    const std::string f =
        indexed ? std::string(field) + "[" + std::to_string(i) + "]"
                : std::string(field);
    const ParamInfo* info = simcore::FindParam(k);
    if (!info) {
      std::string message = "unknown parameter '";
      message += k.substr(0, 40);
      message += "' (platoonlab params lists every key)";
      return Status::InvalidArgument(f, message);
    }
    if (info->kind == ParamKind::kChoice) {
      return Status::InvalidArgument(f,
                                     "'" + k + "' is a choice, not a number");
    }
    if (std::find(out->begin(), out->end(), info) != out->end())
      return Status::InvalidArgument(f, "'" + k + "' is listed twice");
    out->push_back(info);
  }
  return Status::Ok();
}

std::vector<SensitivityStep> PlanSensitivity(
    const simcore::Params& base, const std::vector<const ParamInfo*>& keys) {
  std::vector<SensitivityStep> steps;
  for (const ParamInfo* info : keys) {
    SensitivityStep step{info, info->get(base), {}, {}, ""};
    const double delta = Delta(*info, step.base);
    for (int sign : {-1, +1}) {
      // Rounded as the MPR's steps are (1.1 + 0.11 is 1.21, not
      // 1.2100000000000002), so that a run --set at the value repeats it.
      const double v = std::round((step.base + sign * delta) * 1e12) / 1e12;
      simcore::Params p = base;
      const bool ok = InRange(*info, v) &&
                      simcore::SetParamValue(p, *info, v).ok() &&
                      simcore::ValidateParams(p).ok();
      if (ok) (sign < 0 ? step.down : step.up) = v;
    }
    step.note =
        Note(*info, step.base, step.down.has_value(), step.up.has_value());
    steps.push_back(std::move(step));
  }
  return steps;
}

std::vector<SweepAxis> SensitivitySweep(
    const std::vector<SensitivityStep>& steps) {
  std::vector<SweepAxis> sweep;
  for (const SensitivityStep& s : steps) {
    SweepAxis a;
    a.key = s.info->key;
    a.values.push_back(s.base);
    if (s.down) a.values.push_back(*s.down);
    if (s.up) a.values.push_back(*s.up);
    a.one_at_a_time = true;
    sweep.push_back(std::move(a));
  }
  return sweep;
}

Status StepsFromSweep(const std::vector<SweepAxis>& sweep,
                      std::vector<SensitivityStep>* out) {
  out->clear();
  if (!OneAtATime(sweep))
    return Status::Corruption("sweep", "is not a sensitivity study's");
  for (const SweepAxis& a : sweep) {
    SensitivityStep s;
    s.info = simcore::FindParam(a.key);
    if (!s.info || a.values.empty() || a.values.size() > 3)
      return Status::Corruption("sweep", "unreadable step of '" + a.key + "'");
    s.base = a.values[0];
    for (size_t i = 1; i < a.values.size(); ++i)
      (a.values[i] < s.base ? s.down : s.up) = a.values[i];
    s.note = Note(*s.info, s.base, s.down.has_value(), s.up.has_value());
    out->push_back(std::move(s));
  }
  return Status::Ok();
}

Json SensitivityDocument(const StudySpec& spec,
                         const std::vector<SensitivityStep>& steps,
                         const std::vector<SensitivitySeries>& series) {
  const double followers = std::max(1, spec.params.platoon.n_vehicles - 1);
  const SensitivitySeries& base = series.at(0);
  Json parameters = Json::array();
  size_t point = 1;
  for (const SensitivityStep& step : steps) {
    Json p = Json::object();
    p["key"] = step.info->key;
    p["unit"] = step.info->unit;
    p["base"] = step.base;
    p["step"] =
        step.info->kind == ParamKind::kInteger ? "+-1" : "+-10 % of the value";
    for (int side = 0; side < 2; ++side) {
      const std::optional<double>& v = side == 0 ? step.down : step.up;
      const char* name = side == 0 ? "down" : "up";
      if (!v) {
        p[name] = nullptr;
        continue;
      }
      const SensitivitySeries& moved = series.at(point++);
      const size_t n = std::min(moved.crashes.size(), base.crashes.size());
      Json m = Json::object();
      m["value"] = *v;
      m["crash_rate"] = EstimateJson(paired::PairedDifference(
          Prefix(moved.crashes, n), Prefix(base.crashes, n), 1.0 / followers));
      m["mean_energy_loss_per_iteration_kj"] =
          EstimateJson(paired::PairedDifference(Prefix(moved.energy_kj, n),
                                                Prefix(base.energy_kj, n)));
      p[name] = std::move(m);
    }
    if (!step.note.empty()) p["note"] = step.note;
    p["one_sided"] = !step.down.has_value() || !step.up.has_value();
    parameters.push_back(std::move(p));
  }
  Json doc = Json::object();
  doc["schema"] = kSensitivitySchema;
  doc["algorithm"] = simcore::AlgorithmName(spec.algorithms.at(0));
  doc["mpr"] = spec.mprs.at(0);
  doc["iterations"] = spec.iterations;
  doc["seed"] = spec.seed;
  doc["relative_step"] = kRelativeStep;
  auto mean = [](const paired::Series& s) {
    return s.empty() ? Json(nullptr) : Json(paired::Mean(s));
  };
  doc["base"] = {
      {"crash_rate", base.crashes.empty()
                         ? Json(nullptr)
                         : Json(paired::Mean(base.crashes) / followers)},
      {"mean_energy_loss_per_iteration_kj", mean(base.energy_kj)}};
  doc["parameters"] = std::move(parameters);
  return doc;
}

Json SensitivityProvenance(const simcore::Params& base) {
  return {{"version", kVersion},
          {"git_commit", GitCommitJson()},
          {"config", ConfigToJson(base)}};
}

}  // namespace platoonlab::study
