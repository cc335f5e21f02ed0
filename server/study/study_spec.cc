#include "study/study_spec.h"

#include <algorithm>
#include <cmath>

#include "simcore/format.h"
#include "simcore/platoon.h"
#include "study/points.h"
#include "study/text.h"

namespace platoonlab::study {
namespace {

using simcore::FormatNumber;

Status Bad(std::string_view field, std::string message) {
  return Status::InvalidArgument(std::string(field), std::move(message));
}

// Rounds away the binary noise of from + i * step (0.30000000000000004 -> 0.3).
double Tidy(double v) { return std::round(v * 1e12) / 1e12; }

}  // namespace

simcore::Params StudyDefaults(
    const std::vector<simcore::Algorithm>& algorithms) {
  simcore::Params params;
  if (std::find(algorithms.begin(), algorithms.end(),
                simcore::Algorithm::kTKED) == algorithms.end()) {
    params.tked.algorithm = simcore::TkedAlgorithm::kLbfgs;
  }
  return params;
}

Status CheckIcvPositions(const simcore::Params& params,
                         const std::vector<double>& mprs) {
  if (params.placement.placement != simcore::IcvPlacement::kExplicit)
    return Status::Ok();
  const int n = params.platoon.n_vehicles;
  const int listed = static_cast<int>(params.placement.positions.size());
  for (double mpr : mprs) {
    const int k = simcore::IcvCount(n, mpr);
    if (k > listed) {
      return Bad("icv.positions",
                 "MPR " + FormatNumber(mpr) + " makes " + std::to_string(k) +
                     " of the " + std::to_string(n - 1) +
                     " followers ICVs, but icv.positions lists " +
                     std::to_string(listed) +
                     " (list at least as many cars as the largest MPR needs)");
    }
  }
  return Status::Ok();
}

int64_t IterationsTotal(const StudySpec& spec) {
  return spec.iterations *
         static_cast<int64_t>(spec.algorithms.size() * spec.mprs.size()) *
         SweepPoints(spec.sweep);
}

Status CheckAlgorithmName(std::string_view name, std::string_view field,
                          simcore::Algorithm* out) {
  auto a = simcore::ParseAlgorithm(name);
  if (!a) {
    std::string valid;
    for (simcore::Algorithm x : simcore::AllAlgorithms()) {
      if (!valid.empty()) valid += ", ";
      valid += simcore::AlgorithmName(x);
    }
    std::string message = "unknown algorithm '";
    message += Excerpt(name);
    message += "'; valid: " + valid;
    return Bad(field, std::move(message));
  }
  *out = *a;
  return Status::Ok();
}

Status ParseAlgorithmList(std::string_view csv, std::string_view field,
                          std::vector<simcore::Algorithm>* out) {
  out->clear();
  for (std::string_view name : SplitAt(csv, ',')) {
    simcore::Algorithm a;
    Status s = CheckAlgorithmName(name, field, &a);
    if (!s.ok()) return s;
    if (std::find(out->begin(), out->end(), a) != out->end()) {
      std::string message = "algorithm '";
      message += Excerpt(name);
      message += "' is listed twice";
      return Bad(field, std::move(message));
    }
    out->push_back(a);
  }
  return Status::Ok();
}

Status MprRange(double from, double to, double step, std::string_view field,
                std::vector<double>* out) {
  const std::string f(field);
  if (!(from >= 0.0 && from <= 1.0)) {
    return Bad(f + ".from",
               FormatNumber(from) + " is outside the valid range [0, 1]");
  }
  if (!(to >= 0.0 && to <= 1.0)) {
    return Bad(f + ".to",
               FormatNumber(to) + " is outside the valid range [0, 1]");
  }
  if (!(step > 0.0) || !std::isfinite(step)) {
    return Bad(f + ".step",
               FormatNumber(step) + " must be above 0 (valid range (0, 1])");
  }
  if (to < from) {
    return Bad(f + ".to",
               FormatNumber(to) + " is below from = " + FormatNumber(from));
  }
  const double count = std::floor((to - from) / step + 1e-9);
  if (count + 1 > static_cast<double>(kMaxMprPoints)) {
    return Bad(f + ".step", FormatNumber(step) + " gives more than " +
                                std::to_string(kMaxMprPoints) + " MPR points");
  }
  out->clear();
  for (int i = 0; i <= static_cast<int>(count); ++i)
    out->push_back(Tidy(from + i * step));
  return CheckMprList(*out, field);
}

Status ParseMprText(std::string_view text, std::string_view field,
                    std::vector<double>* out) {
  if (text.find(':') != std::string_view::npos) {
    auto parts = SplitAt(text, ':');
    double v[3];
    if (parts.size() != 3 || !ParseFiniteDouble(parts[0], &v[0]) ||
        !ParseFiniteDouble(parts[1], &v[1]) ||
        !ParseFiniteDouble(parts[2], &v[2])) {
      std::string message = "'";
      message += Excerpt(text);
      message +=
          "' is not from:to:step (e.g. 0:1:0.1) or a list (e.g. 0,0.5,1)";
      return Bad(field, std::move(message));
    }
    return MprRange(v[0], v[1], v[2], field, out);
  }
  out->clear();
  for (std::string_view part : SplitAt(text, ',')) {
    double v;
    if (!ParseFiniteDouble(part, &v)) {
      std::string message = "'";
      message += Excerpt(part);
      message +=
          "' is not a number; expected from:to:step or a list of MPRs in [0, "
          "1]";
      return Bad(field, std::move(message));
    }
    out->push_back(v);
  }
  return CheckMprList(*out, field);
}

Status CheckMprList(const std::vector<double>& mprs, std::string_view field) {
  if (mprs.empty()) return Bad(field, "needs at least one MPR in [0, 1]");
  if (mprs.size() > kMaxMprPoints) {
    return Bad(field, std::to_string(mprs.size()) + " MPR points; at most " +
                          std::to_string(kMaxMprPoints));
  }
  for (size_t i = 0; i < mprs.size(); ++i) {
    if (!(mprs[i] >= 0.0 && mprs[i] <= 1.0)) {
      return Bad(field,
                 FormatNumber(mprs[i]) + " is outside the valid range [0, 1]");
    }
  }
  return CheckDistinctPoints(mprs, field);
}

Status CheckIterations(int64_t iterations, std::string_view field) {
  if (iterations < 1 || iterations > kMaxIterationsPerPoint) {
    return Bad(field, std::to_string(iterations) +
                          " is outside the valid range [1, " +
                          std::to_string(kMaxIterationsPerPoint) + "]");
  }
  return Status::Ok();
}

Status CheckSeed(int64_t seed, std::string_view field) {
  if (seed < 0) {
    return Bad(field, std::to_string(seed) +
                          " is outside the valid range [0, " +
                          std::to_string(kMaxSeed) + "]");
  }
  return Status::Ok();
}

}  // namespace platoonlab::study
