// The paper's claims checked on per-iteration records (docs/reproduction.md):
// a pure function from the records of a study's (algorithm, MPR) points to the
// claims document `platoonlab.claims/1` (without its provenance, which the
// caller adds). The CLI's `reproduce` fills the records from its run; a server
// can fill them from its stored iterations and crashes tables.
//
// Statistics are paired: iteration j of every point is the same platoon
// (docs/model.md section 2), so comparisons between algorithms or MPRs are
// made on per-iteration differences over the iterations both points have
// (index 0..min(N_a, N_b)-1), with normal 95 % intervals and Holm's
// adjustment over the comparisons of a claim.
#ifndef PLATOONLAB_STUDY_CLAIMS_H_
#define PLATOONLAB_STUDY_CLAIMS_H_

#include <string>
#include <vector>

#include "simcore/types.h"
#include "study/config_json.h"
#include "study/study_row.h"

namespace platoonlab::study {

inline constexpr const char* kClaimsSchema = "platoonlab.claims/1";

// One recorded crash (docs/model.md section 6).
struct CrashOutcome {
  int car = 0;                 // striking car, 2..cars
  double energy_loss_j = 0.0;  // [J] eq. (16)
};

// One iteration of one point: what the claims need of its record.
struct IterationOutcome {
  int crashes = 0;             // recorded crashes
  double energy_loss_j = 0.0;  // [J] summed over the recorded crashes
  std::vector<CrashOutcome> crashes_list;  // one per recorded crash
};

// The records of one (algorithm, MPR) point; iterations[j] is iteration j of
// the study (the same platoon in every point), with no gaps.
struct PointRecords {
  std::string algorithm;  // "DB", "SD", "SMC", "TKED"
  double mpr = 0.0;       // in [0, 1]
  std::vector<IterationOutcome> iterations;
};

struct ClaimsInput {
  int cars = 11;  // platoon.n_vehicles, lead included
  std::vector<PointRecords> points;
};

// The outcome of a simulator record.
IterationOutcome OutcomeOf(const simcore::IterationRecord& record);

// {"schema": "platoonlab.claims/1", "claims": [{"id", "text", "source",
// "metric", "verdict", "evidence", "readings"?}, ...]}; verdicts are "pass",
// "fail", "partial", "not_covered" (a point the claim needs is missing) and
// "info" (claim 14, the level). Claims that depend on the reading of the
// paper's "average crash rate" are evaluated under both: "verdict" and
// "evidence" are those of the crash_rate reading, "readings" holds both
// ({"crash_rate": {...}, "any_crash_probability": {...}}).
Json EvaluateClaims(const ClaimsInput& input);

// What a server stores instead of the document when it is that of no records
// at all (every claim not_covered: a study that is not the paper's design);
// the document is built again on read (NotCoveredClaims).
inline constexpr const char* kClaimsNotCovered = "not_covered";

// EvaluateClaims of no records for a platoon of `cars` (lead included).
Json NotCoveredClaims(int cars);

// The stored study's claims document as served: `claims` (EvaluateClaims)
// with the provenance of `row` (study, seed, iterations, algorithms, mpr,
// finished, config), one line of JSON.
std::string ClaimsDocumentText(Json claims, const StudyRow& row);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_CLAIMS_H_
