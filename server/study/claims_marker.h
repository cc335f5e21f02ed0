// The claims document of a study whose claims depend only on which points it
// has, not on their records (every claim not_covered: a study that is not the
// paper's design). Such a study stores study::kClaimsNotCovered instead of the
// document (7.7 KB), which is built again on read from the study's plan.
#ifndef PLATOONLAB_STUDY_CLAIMS_MARKER_H_
#define PLATOONLAB_STUDY_CLAIMS_MARKER_H_

#include "study/claims.h"
#include "study/study_plan.h"

namespace platoonlab::study {

// EvaluateClaims of `plan`'s points, each with one iteration of no crash.
// The claims builder stores the marker only when the document of the real
// records equals this one, so the document built on read is the same.
Json PointsOnlyClaims(const StudyPlan& plan);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_CLAIMS_MARKER_H_
