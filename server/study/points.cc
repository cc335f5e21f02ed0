#include "study/points.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "simcore/format.h"

namespace platoonlab::study {

bool SamePoint(double a, double b) {
  return std::fabs(a - b) < kPointTolerance;
}

int FindPoint(const std::vector<double>& points, double value) {
  int best = -1;
  for (size_t i = 0; i < points.size(); ++i) {
    const double d = std::fabs(points[i] - value);
    if (d < kPointTolerance &&
        (best < 0 || d < std::fabs(points[static_cast<size_t>(best)] - value)))
      best = static_cast<int>(i);
  }
  return best;
}

simcore::Status CheckDistinctPoints(const std::vector<double>& values,
                                    std::string_view field) {
  // In value order the closest pair is a neighbouring one; the message names
  // the two in the order they were given.
  std::vector<size_t> order(values.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return values[a] < values[b] || (values[a] == values[b] && a < b);
  });
  for (size_t k = 1; k < order.size(); ++k) {
    size_t i = order[k - 1], j = order[k];
    if (!SamePoint(values[i], values[j])) continue;
    if (i > j) std::swap(i, j);
    using simcore::FormatNumber;
    if (values[i] == values[j]) {
      return simcore::Status::InvalidArgument(
          std::string(field), FormatNumber(values[i]) + " is listed twice");
    }
    return simcore::Status::InvalidArgument(
        std::string(field),
        FormatNumber(values[i]) + " and " + FormatNumber(values[j]) +
            " are closer than the tolerance " + FormatNumber(kPointTolerance) +
            " within which a filter (?mpr=) names a point; points must be at "
            "least " +
            FormatNumber(kPointTolerance) + " apart");
  }
  return simcore::Status::Ok();
}

}  // namespace platoonlab::study
