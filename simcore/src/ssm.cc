#include "simcore/ssm.h"

#include "det_math.h"

namespace simcore {

double InjuryRisk(const SsmParams& ssm, double delta_v_mps) {
  if (!(delta_v_mps > 0.0)) return 0.0;
  const double r =
      DetPowInt(ssm.injury_dv50_mps / delta_v_mps, ssm.injury_shape);
  return 1.0 / (1.0 + r);
}

}  // namespace simcore
