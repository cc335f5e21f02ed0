// The human driver seam (internal to simcore): the HV drivers of one
// simulator, one model per value of hv.model, made through the driver
// catalogue (catalogue.cc). The simulator calls Sense at the start of every
// step and then Decide. Adding a driver model: docs/architecture.md.
#ifndef SIMCORE_SRC_DRIVER_H_
#define SIMCORE_SRC_DRIVER_H_

#include <memory>
#include <span>

#include "simcore/params.h"
#include "simcore/platoon.h"

namespace simcore {

class Driver {
 public:
  virtual ~Driver() = default;

  // Before step 0 of an iteration on `platoon` (every car at v0, a = 0);
  // `platoon` outlives the iteration.
  virtual void BeginIteration(const Platoon& platoon) = 0;

  // The start of step k: the state of every car at step k and the commands of
  // the step before (0 before step 0).
  virtual void Sense(int k, const double* x_m, const double* v_mps,
                     const double* a_mps2, const double* a_des_prev) = 0;

  // Writes a_des[i] of step k before the simulator's clamp, for each HV index
  // i in `hvs` (0-based car indices, ascending).
  virtual void Decide(int k, std::span<const int> hvs, double* a_des) = 0;

  // Per car: the step its brake lights came on, and the step its driver's
  // reaction clock started; -1 while not (and throughout for a model without
  // them). The ICVs' view carries both (step_view.h).
  virtual const int* brake_steps() const = 0;
  virtual const int* cue_steps() const = 0;
};

// The catalogue's driver model for params.hv.model.
std::unique_ptr<Driver> MakeDriver(const Params& params);

}  // namespace simcore

#endif  // SIMCORE_SRC_DRIVER_H_
