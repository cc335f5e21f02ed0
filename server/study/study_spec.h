// What a study asks for (algorithms x MPRs x iterations, seed, parameters), and
// its validation, shared by the CLI and the REST API (the domain layer: no
// JSON, SQL or HTTP).
#ifndef PLATOONLAB_STUDY_STUDY_SPEC_H_
#define PLATOONLAB_STUDY_STUDY_SPEC_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "simcore/params.h"
#include "simcore/status.h"
#include "simcore/types.h"
#include "study/sweep.h"

namespace platoonlab::study {

using simcore::Status;

inline constexpr int64_t kMaxIterationsPerPoint = 10'000'000;
inline constexpr int64_t kMaxSeed =
    INT64_MAX;  // seeds are stored as SQLite INTEGER
inline constexpr size_t kMaxMprPoints = 1001;

struct StudySpec {
  std::string name;
  std::vector<simcore::Algorithm>
      algorithms;             // no duplicates, in the order asked
  std::vector<double> mprs;   // each in [0, 1], no duplicates
  int64_t iterations = 1000;  // per (algorithm, MPR) point
  int64_t seed = 42;
  simcore::Params params;
  // Parameters swept besides the MPR (study/sweep.h); empty: the MPR only.
  std::vector<SweepAxis> sweep;
};

// The parameters a new study starts from, before its overrides: today's
// defaults, except that a study that runs no TKED keeps tked.algorithm =
// lbfgs, the default before newton. The solver of an algorithm the study does
// not run changes none of its records; kept, it leaves the configuration,
// summary and request hash of every study without TKED as they were
// (docs/tked.md section 3, "Which solver a study runs").
simcore::Params StudyDefaults(
    const std::vector<simcore::Algorithm>& algorithms);

// "SD,DB,SMC" -> algorithms; `field` names the option in errors.
Status ParseAlgorithmList(std::string_view csv, std::string_view field,
                          std::vector<simcore::Algorithm>* out);
Status CheckAlgorithmName(std::string_view name, std::string_view field,
                          simcore::Algorithm* out);
// from:to:step, inclusive; 0.1 steps give exactly 0.0, 0.1, ..., 1.0.
Status MprRange(double from, double to, double step, std::string_view field,
                std::vector<double>* out);
// "0:1:0.1" (a range) or "0,0.2,0.5" (a list).
Status ParseMprText(std::string_view text, std::string_view field,
                    std::vector<double>* out);
// Each value in [0, 1], no duplicates, at most kMaxMprPoints.
Status CheckMprList(const std::vector<double>& mprs, std::string_view field);
Status CheckIterations(int64_t iterations, std::string_view field);
Status CheckSeed(int64_t seed, std::string_view field);

// icv.placement = explicit: the largest MPR's ICV count within the listed
// positions (docs/model.md section 11.1); errors name icv.positions.
Status CheckIcvPositions(const simcore::Params& params,
                         const std::vector<double>& mprs);

// Iterations over all (algorithm, MPR, sweep) points: what a study's progress
// counts up to and what the per-study quota limits.
int64_t IterationsTotal(const StudySpec& spec);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_STUDY_SPEC_H_
