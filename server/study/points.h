// The points of a study's axes (its MPR list today, any swept value later):
// the tolerance within which a filter (`?mpr=`) names a point, and the rule
// that keeps a study's points further apart than it, so that every filter
// names exactly one stored point and every stored point can be named.
#ifndef PLATOONLAB_STUDY_POINTS_H_
#define PLATOONLAB_STUDY_POINTS_H_

#include <string_view>
#include <vector>

#include "simcore/status.h"

namespace platoonlab::study {

// A value names a point when it is closer to it than this.
inline constexpr double kPointTolerance = 1e-9;

// |a - b| < kPointTolerance.
bool SamePoint(double a, double b);

// The index of the point of `points` that `value` names (the nearest of
// those within kPointTolerance), or -1 when it names none.
int FindPoint(const std::vector<double>& points, double value);

// Ok when every two of `values` are at least kPointTolerance apart;
// otherwise an invalid-argument Status for `field` naming the two values and
// the tolerance (equal values: "listed twice").
simcore::Status CheckDistinctPoints(const std::vector<double>& values,
                                    std::string_view field);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_POINTS_H_
