// Hand-built platoons for tests: every quantity chosen, nothing drawn.
#ifndef PLATOONLAB_TESTS_SIMCORE_TEST_PLATOONS_H_
#define PLATOONLAB_TESTS_SIMCORE_TEST_PLATOONS_H_

#include <vector>

#include "simcore/platoon.h"

namespace simcore::testing {

struct CarSpec {
  double mass_kg = 1500.0;
  double length_m = 4.0;
  double max_decel_mps2 = 5.0;
  double gap_m = 30.0;  // to the predecessor (ignored for car 1)
  double reaction_time_s = 1.0;
  double sensitivity_per_s = 1.0;
};

// Cars in order 1..n; `icv_order` lists car numbers (the first k become ICVs).
inline Platoon MakePlatoon(double v0_mps, const std::vector<CarSpec>& cars,
                           std::vector<int> icv_order = {}) {
  Platoon p;
  p.n = static_cast<int>(cars.size());
  p.v0_mps = v0_mps;
  for (int i = 0; i < p.n; ++i) {
    const CarSpec& c = cars[i];
    p.mass_kg.push_back(c.mass_kg);
    p.length_m.push_back(c.length_m);
    p.max_decel_mps2.push_back(c.max_decel_mps2);
    p.gap_m.push_back(i == 0 ? 0.0 : c.gap_m);
    p.reaction_time_s.push_back(i == 0 ? 0.0 : c.reaction_time_s);
    p.sensitivity_per_s.push_back(i == 0 ? 0.0 : c.sensitivity_per_s);
    p.x0_m.push_back(i == 0 ? 0.0
                            : p.x0_m[i - 1] - p.length_m[i - 1] - c.gap_m);
  }
  for (int car = 2; car <= p.n; ++car) {
    bool listed = false;
    for (int c : icv_order) listed = listed || c == car;
    if (!listed) icv_order.push_back(car);
  }
  p.icv_order = icv_order;
  return p;
}

}  // namespace simcore::testing

#endif  // PLATOONLAB_TESTS_SIMCORE_TEST_PLATOONS_H_
