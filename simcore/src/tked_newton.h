// TKED's own solver (tked.algorithm = newton, docs/tked.md section 3): a
// projected Gauss-Newton method for the box-constrained problem of one step
// (TkedProblem), warm-started from the shifted previous plan. No allocation
// per solve once the largest dimension has been seen; no NLopt.
#ifndef SIMCORE_SRC_TKED_NEWTON_H_
#define SIMCORE_SRC_TKED_NEWTON_H_

#include <vector>

#include "simcore/params.h"
#include "tked_problem.h"

namespace simcore {

struct TkedNewtonResult {
  // The plan satisfies the optimality test (or no descent is left at the
  // resolution of the line search); false: budget exhausted or non-finite.
  bool converged = false;
  bool stalled = false;  // converged by a line search that found no descent
  int evaluations = 0;   // cost evaluations (with or without derivatives)
  int iterations = 0;    // Newton steps taken
  double cost = 0.0;     // at the returned plan
};

class TkedNewtonSolver {
 public:
  explicit TkedNewtonSolver(const TkedParams& tked) : tked_(tked) {}

  // Minimises problem.Cost over [lower, upper] from `z` (dimension() values,
  // inside the bounds), in place. Stops when the Newton decrement on the free
  // variables predicts a decrease of at most ftol_rel * cost (or the step is
  // below xtol_rel of the plan), the variables at a bound whose gradient
  // points out of the box held there: the box-KKT conditions to that
  // tolerance. A warm start that already passes costs one evaluation.
  TkedNewtonResult Solve(const TkedProblem& problem, const double* lower,
                         const double* upper, double* z);

  // max_i |z_i - clamp(z_i - g_i, l_i, u_i)|: 0 exactly at a box-KKT point.
  static double ProjectedGradientNorm(int n, const double* z, const double* g,
                                      const double* lower, const double* upper);

 private:
  // Reduced Newton step on the free set of (z_, grad_, hess_) into step_;
  // returns the decrement -g_F . d_F (>= 0).
  double NewtonStep(int n, int band, const double* lower, const double* upper);
  // The epsilon-active set at trial_ (free_, held_, the held variables' moves
  // onto their bounds in step_, and their part of the decrement).
  void ActiveSet(int n, const double* lower, const double* upper);

  const TkedParams& tked_;
  double marquardt_ = 0.0;  // the damping of the reduced Hessian's diagonal
  std::vector<double> grad_, hess_, trial_, trial_grad_, step_;
  std::vector<double> reduced_, rhs_;
  std::vector<int> free_, held_;
  double held_decrement_ = 0.0;
  // What reduced_ holds the factor of: the Hessian's version (bumped at each
  // BandHessian), the Marquardt damping and the free set.
  long long hessian_version_ = 0, factor_hessian_ = -1;
  double factor_marquardt_ = 0.0;
  std::vector<int> factor_free_;
  std::vector<int> envelope_;  // per free variable: its column's last row
};

}  // namespace simcore

#endif  // SIMCORE_SRC_TKED_NEWTON_H_
