// Sensitivity at a glance (docs/model.md, "Sensitivity"): each numeric
// parameter moved up and down around its value by a documented step, on the
// same platoons (common random numbers), with the paired change of the crash
// rate and of the energy loss per iteration. The planning (the steps, as a
// one-at-a-time sweep, study/sweep.h) and the document (schema
// platoonlab.sensitivity/1) are shared by `platoonlab sensitivity` and the
// server's sensitivity studies (GET /api/v1/studies/{id}/sensitivity).
#ifndef PLATOONLAB_STUDY_SENSITIVITY_H_
#define PLATOONLAB_STUDY_SENSITIVITY_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "simcore/param_registry.h"
#include "simcore/params.h"
#include "simcore/status.h"
#include "study/config_json.h"
#include "study/paired_stats.h"
#include "study/study_spec.h"
#include "study/sweep.h"

namespace platoonlab::study {

inline constexpr const char* kSensitivitySchema = "platoonlab.sensitivity/1";
// A real parameter moves by this share of its value (of its range's width
// when the value is 0); an integer one by 1.
inline constexpr double kRelativeStep = 0.1;
// A sensitivity study's kind (the study resource's "kind").
inline constexpr const char* kSensitivityKind = "sensitivity";

// The default keys: the quantities the paper draws and the ICVs' reaction.
std::vector<std::string> DefaultSensitivityKeys();

// The keys named by `names` (empty: the defaults; {"all"}: every numeric
// parameter of the registry): each known, not a choice, listed once. Errors
// name `field` ("--keys", or "keys[i]" when `indexed`).
simcore::Status ResolveSensitivityKeys(
    const std::vector<std::string>& names, std::string_view field, bool indexed,
    std::vector<const simcore::ParamInfo*>* out);

// One key's steps: value -/+ step within its range (one-sided at an edge,
// and none where the moved configuration is invalid).
struct SensitivityStep {
  const simcore::ParamInfo* info = nullptr;
  double base = 0;
  std::optional<double> down, up;
  std::string note;  // empty when both sides move
};

std::vector<SensitivityStep> PlanSensitivity(
    const simcore::Params& base,
    const std::vector<const simcore::ParamInfo*>& keys);

// The steps as a one-at-a-time sweep: one axis per key, its values
// [base, down?, up?]; sweep point 0 is the base, then each key's down and up
// in turn (the order of the document's parameters).
std::vector<SweepAxis> SensitivitySweep(
    const std::vector<SensitivityStep>& steps);

// The steps back from a stored one-at-a-time sweep (the notes derived again);
// Corruption when it is not one.
simcore::Status StepsFromSweep(const std::vector<SweepAxis>& sweep,
                               std::vector<SensitivityStep>* out);

// A run's per-iteration crashes and energy loss [kJ], by iteration.
struct SensitivitySeries {
  paired::Series crashes, energy_kj;
};

// The platoonlab.sensitivity/1 document (without provenance) of `spec` (one
// algorithm, one MPR; spec.params the base) over `series`, indexed by sweep
// point (SensitivitySweep). A series shorter than the others is paired over
// the iterations both have (a study still running); a side with no paired
// iteration has null estimates and n = 0.
Json SensitivityDocument(const StudySpec& spec,
                         const std::vector<SensitivityStep>& steps,
                         const std::vector<SensitivitySeries>& series);

// The provenance block: version, git commit and the base configuration.
Json SensitivityProvenance(const simcore::Params& base);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_SENSITIVITY_H_
