// TKED, eqs. (8)-(11): the cooperative MPC. It solves TkedProblem
// (tked_problem.h) with NLopt, which stays inside tked_controller.cc.
#ifndef SIMCORE_SRC_TKED_CONTROLLER_H_
#define SIMCORE_SRC_TKED_CONTROLLER_H_

#include <memory>
#include <span>
#include <vector>

#include "controller.h"
#include "tked_newton.h"
#include "tked_problem.h"

namespace nlopt {
class opt;
}

namespace simcore {

std::unique_ptr<Controller> MakeTkedController(const Params& params);

// One solve of a step problem under tked.algorithm, as the controller runs it
// (NLopt's algorithms or newton; the corpus test and benchmark call it too).
// Keeps its solvers' storage between solves.
class TkedStepSolver {
 public:
  explicit TkedStepSolver(const Params& params);
  ~TkedStepSolver();
  TkedStepSolver(const TkedStepSolver&) = delete;
  TkedStepSolver& operator=(const TkedStepSolver&) = delete;

  // From the warm start *z (inside [lower, upper]), in place; adds the cost
  // evaluations to *evaluations. False where the controller falls back to SD
  // (an NLopt error, the evaluation cap, no convergence, a non-finite cost).
  bool Solve(const TkedProblem& problem, const std::vector<double>& lower,
             const std::vector<double>& upper, std::vector<double>* z,
             long long* evaluations);

 private:
  bool SolveNlopt(const TkedProblem& problem, const std::vector<double>& lower,
                  const std::vector<double>& upper, std::vector<double>* z,
                  long long* evaluations);
  // One optimizer per dimension, created on first use (NLopt allocates on
  // create).
  nlopt::opt& Optimizer(int dim);

  const Params& params_;
  TkedNewtonSolver newton_;
  std::vector<std::unique_ptr<nlopt::opt>> optimizers_;
};

// A step problem as the controller meets it, after the zero-plan screen: for
// the tool that records the corpus of tests/simcore/tked_corpus.txt. `view`,
// `group` and `previous_plan` (the shifted previous plan, group.size() *
// blocks values, before clamping) are what TkedProblem::Build takes;
// `fallback` tells whether the solve fell back to SD.
struct TkedSolveObservation {
  const StepView* view;
  std::span<const int> group;
  const double* previous_plan;
  bool fallback;
};
using TkedSolveObserver = void (*)(const TkedSolveObservation& observation,
                                   void* context);
// Per thread, for the controllers that run on it; nullptr (the default)
// observes nothing. Observing never changes a decision.
void SetTkedSolveObserver(TkedSolveObserver observer, void* context);

}  // namespace simcore

#endif  // SIMCORE_SRC_TKED_CONTROLLER_H_
