// TKED, eqs. (8)-(11): the cooperative MPC. It solves TkedProblem
// (tked_problem.h) with NLopt, which stays inside tked_controller.cc.
#ifndef SIMCORE_SRC_TKED_CONTROLLER_H_
#define SIMCORE_SRC_TKED_CONTROLLER_H_

#include <memory>

#include "controller.h"

namespace simcore {

std::unique_ptr<Controller> MakeTkedController(const Params& params);

}  // namespace simcore

#endif  // SIMCORE_SRC_TKED_CONTROLLER_H_
