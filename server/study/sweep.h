// Sweeps: a study may vary one or two numeric parameters of the registry
// besides the MPR (docs/model.md section "Sweeps"). A study's points are then
// the grid sweep x MPR, identified by the point index
//
//   point = sweep_index * n_mprs + mpr_index,
//   sweep_index = i_0 * n_1 + i_1   (the first sweep outermost),
//
// which for a study without a sweep is its mpr_index, so that nothing stored
// changes meaning. Iteration j is the same draw of the random streams at every
// point (common random numbers).
#ifndef PLATOONLAB_STUDY_SWEEP_H_
#define PLATOONLAB_STUDY_SWEEP_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "simcore/params.h"
#include "simcore/status.h"

namespace platoonlab::study {

// At most two swept parameters; at most this many values per sweep, and this
// many sweep points (the product) in a study.
inline constexpr size_t kMaxSweeps = 2;
inline constexpr size_t kMaxSweepValues = 1001;
inline constexpr int64_t kMaxSweepPoints = 10'000;

struct SweepAxis {
  std::string key;             // a numeric registry key (simcore::FindParam)
  std::vector<double> values;  // in the order asked, distinct
  // A sensitivity study's axes (study/sensitivity.h) vary one at a time: its
  // values[0] is the key's base value and the sweep points are the base (all
  // axes at values[0]) and then each axis's further values in turn, the
  // other axes at their base. Set on every axis of such a sweep, or on none.
  bool one_at_a_time = false;
};

// The sweep's axes vary one at a time (a sensitivity study's).
bool OneAtATime(const std::vector<SweepAxis>& sweep);

// from:to:step (inclusive, like the MPR's) of `key`; `field` names the sweep
// in errors ("--sweep", "sweep[0]").
simcore::Status SweepRange(std::string_view key, double from, double to,
                           double step, std::string_view field, SweepAxis* out);

// "KEY=from:to:step" or "KEY=v1,v2,..." (the CLI's --sweep).
simcore::Status ParseSweepText(std::string_view text, std::string_view field,
                               SweepAxis* out);

// The whole sweep of a study: at most kMaxSweeps, each key a known numeric
// (real or integer) parameter swept once and not also the MPR, every value
// in the key's range (integers integral), values further apart than the
// filters' tolerance (study/points.h), at most kMaxSweepValues per sweep and
// kMaxSweepPoints in all, and every sweep point a valid configuration over
// `base`. `field` is "sweep" (the request) or "--sweep".
simcore::Status CheckSweep(const std::vector<SweepAxis>& sweep,
                           const simcore::Params& base, std::string_view field);

// An integer parameter (simcore::ParamKind::kInteger): its sweep values are
// written as integers (JSON, CSV), a real one's as numbers.
bool SweepKeyIsInteger(std::string_view key);

// Sweep points: the product of the sweeps' sizes, 1 without a sweep; one at
// a time: 1 + the sum of (size - 1).
int64_t SweepPoints(const std::vector<SweepAxis>& sweep);

// The index into sweep[axis].values of sweep point `sweep_index`.
int SweepValueIndex(const std::vector<SweepAxis>& sweep, int64_t sweep_index,
                    size_t axis);

// The (key, value) of each sweep at sweep point `sweep_index`.
std::vector<std::pair<std::string, double>> SweepValuesAt(
    const std::vector<SweepAxis>& sweep, int64_t sweep_index);

// `base` with the values of sweep point `sweep_index` set.
simcore::Params ParamsAtSweepPoint(const simcore::Params& base,
                                   const std::vector<SweepAxis>& sweep,
                                   int64_t sweep_index);

// The sweep index whose values `wanted` names (each key of the sweep once,
// within the filters' tolerance); -1 when none. Keys of `wanted` not in the
// sweep do not match.
int64_t FindSweepPoint(
    const std::vector<SweepAxis>& sweep,
    const std::vector<std::pair<std::string, double>>& wanted);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_SWEEP_H_
