// The ICV controller interface (internal to simcore). A controller decides the
// desired accelerations of all ICVs of a step at once, so that a cooperative
// planner (TKED) and per-car rules (DB, SD, SMC) plug in the same way. Adding
// an algorithm = one file pair + one line in MakeController + tests.
#ifndef SIMCORE_SRC_CONTROLLER_H_
#define SIMCORE_SRC_CONTROLLER_H_

#include <memory>
#include <span>

#include "simcore/params.h"
#include "simcore/types.h"
#include "step_view.h"

namespace simcore {

struct SolverCounters {
  int solves = 0;
  int fallbacks = 0;
  long long evaluations = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Called before the first step of every iteration.
  virtual void BeginIteration(const StepView& initial,
                              std::span<const int> icvs) {
    (void)initial;
    (void)icvs;
  }
  // Writes a_des[i] for each ICV index i in `icvs` (0-based car index,
  // ascending). The simulator clamps every a_des to [-D_i, a_max] afterwards.
  virtual void Decide(const StepView& view, std::span<const int> icvs,
                      double* a_des) = 0;
  // Counters since BeginIteration (cooperative solvers only).
  virtual SolverCounters counters() const { return {}; }
};

// One controller per algorithm; `params` outlives it.
std::unique_ptr<Controller> MakeController(Algorithm algorithm,
                                           const Params& params);

}  // namespace simcore

#endif  // SIMCORE_SRC_CONTROLLER_H_
