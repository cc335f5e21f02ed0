// The ICV controller interface (internal to simcore). A controller decides the
// desired accelerations of all ICVs of a step at once, so that a cooperative
// planner (TKED) and per-car rules (DB, SD, SMC) plug in the same way. Adding an
// algorithm = one file pair + one line in MakeController + tests.
#ifndef SIMCORE_SRC_CONTROLLER_H_
#define SIMCORE_SRC_CONTROLLER_H_

#include <memory>
#include <span>

#include "simcore/params.h"
#include "simcore/platoon.h"
#include "simcore/types.h"

namespace simcore {

// The world at the start of step k as the ICVs see it (arrays index 0 = car 1).
struct StepView {
  int step = 0;  // k
  int n = 0;
  const double* x_m = nullptr;     // positions at step k
  const double* v_mps = nullptr;   // speeds at step k
  const double* a_mps2 = nullptr;  // actual accelerations at step k
  const VehicleType* type = nullptr;
  const Platoon* platoon = nullptr;  // masses, lengths, max decels, initial gaps
  // V2V (comm_delay steps late): the lead's state at step k - comm_delay (the
  // initial state while k < comm_delay) and whether its brake event has arrived.
  double lead_v_msg_mps = 0.0;
  double lead_a_msg_mps2 = 0.0;
  bool lead_brake_received = false;
};

struct SolverCounters {
  int solves = 0;
  int fallbacks = 0;
  long long evaluations = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Called before the first step of every iteration.
  virtual void BeginIteration(const StepView& initial, std::span<const int> icvs) {
    (void)initial;
    (void)icvs;
  }
  // Writes a_des[i] for each ICV index i in `icvs` (0-based car index, ascending).
  // The simulator clamps every a_des to [-D_i, a_max] afterwards.
  virtual void Decide(const StepView& view, std::span<const int> icvs,
                      double* a_des) = 0;
  // Counters since BeginIteration (cooperative solvers only).
  virtual SolverCounters counters() const { return {}; }
};

// One controller per algorithm; `params` outlives it.
std::unique_ptr<Controller> MakeController(Algorithm algorithm, const Params& params);

}  // namespace simcore

#endif  // SIMCORE_SRC_CONTROLLER_H_
