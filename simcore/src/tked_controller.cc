// TKED, eqs. (8)-(11): a central receding-horizon planner for the ICVs, solved
// with NLopt on the exact gradient of the predicted danger (docs/tked.md).
#include "tked_controller.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>
#include <nlopt.hpp>
#include <vector>

#include "sd_controller.h"
#include "tked_newton.h"
#include "tked_problem.h"

namespace simcore {

namespace {

thread_local TkedSolveObserver solve_observer = nullptr;
thread_local void* solve_observer_context = nullptr;

nlopt::algorithm NloptAlgorithm(TkedAlgorithm choice) {
  switch (choice) {
    case TkedAlgorithm::kSlsqp:
      return nlopt::LD_SLSQP;
    case TkedAlgorithm::kMma:
      return nlopt::LD_MMA;
    case TkedAlgorithm::kCcsaq:
      return nlopt::LD_CCSAQ;
    case TkedAlgorithm::kLbfgs:
    default:
      return nlopt::LD_LBFGS;
  }
}

struct Objective {
  const TkedProblem* problem;
  long long evaluations;
};

double ObjectiveThunk(unsigned /*n*/, const double* z, double* grad,
                      void* data) {
  auto* o = static_cast<Objective*>(data);
  ++o->evaluations;
  return o->problem->Cost(z, grad);
}

}  // namespace

TkedStepSolver::TkedStepSolver(const Params& params)
    : params_(params), newton_(params.tked) {}
TkedStepSolver::~TkedStepSolver() = default;

bool TkedStepSolver::Solve(const TkedProblem& problem,
                           const std::vector<double>& lower,
                           const std::vector<double>& upper,
                           std::vector<double>* z, long long* evaluations) {
  if (params_.tked.algorithm == TkedAlgorithm::kNewton) {
    // TKED's own solver (tked_newton.h): the same counters and fallback.
    const TkedNewtonResult r =
        newton_.Solve(problem, lower.data(), upper.data(), z->data());
    *evaluations += r.evaluations;
    return r.converged && std::isfinite(r.cost);
  }
  return SolveNlopt(problem, lower, upper, z, evaluations);
}

// NLopt on *z (in place); the evaluations it asks for are counted.
bool TkedStepSolver::SolveNlopt(const TkedProblem& problem,
                                const std::vector<double>& lower,
                                const std::vector<double>& upper,
                                std::vector<double>* z,
                                long long* evaluations) {
  const int dim = problem.dimension();
  nlopt::opt& opt = Optimizer(dim);
  Objective objective{&problem, 0};
  bool ok = false;
  try {
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(ObjectiveThunk, &objective);
    double f = 0.0;
    const nlopt::result result = opt.optimize(*z, f);
    ok = result > 0 && result != nlopt::MAXEVAL_REACHED &&
         result != nlopt::MAXTIME_REACHED && std::isfinite(f);
  } catch (...) {
    // nlopt::roundoff_limited, forced_stop, std::runtime_error: a failed
    // solve.
    ok = false;
  }
  *evaluations += objective.evaluations;
  return ok;
}

// One optimizer per dimension, created on first use (NLopt allocates on
// create).
nlopt::opt& TkedStepSolver::Optimizer(int dim) {
  if (static_cast<int>(optimizers_.size()) <= dim) optimizers_.resize(dim + 1);
  auto& slot = optimizers_[dim];
  if (!slot) {
    slot = std::make_unique<nlopt::opt>(NloptAlgorithm(params_.tked.algorithm),
                                        static_cast<unsigned>(dim));
    slot->set_xtol_rel(params_.tked.xtol_rel);
    slot->set_maxeval(params_.tked.max_evaluations);
    slot->set_ftol_rel(params_.tked.ftol_rel);
    // L-BFGS only; NLopt's default heuristic stores thousands of pairs.
    slot->set_vector_storage(params_.tked.lbfgs_memory);
  }
  return *slot;
}

namespace {

class TkedController final : public Controller {
 public:
  explicit TkedController(const Params& params)
      : params_(params), problem_(params), solver_(params) {}

  void BeginIteration(const StepView& initial, std::span<const int>) override {
    counters_ = {};
    plan_.assign(static_cast<size_t>(initial.n) * problem_.blocks(), 0.0);
  }

  void Decide(const StepView& view, std::span<const int> icvs,
              double* a_des) override {
    // Cars outside the planner's set are predicted open loop, so the problem
    // splits exactly into one independent problem per run of adjacent ICVs.
    size_t begin = 0;
    while (begin < icvs.size()) {
      size_t end = begin + 1;
      while (end < icvs.size() && icvs[end] == icvs[end - 1] + 1) ++end;
      DecideGroup(view, icvs.subspan(begin, end - begin), a_des);
      begin = end;
    }
  }

  SolverCounters counters() const override { return counters_; }

 private:
  void DecideGroup(const StepView& view, std::span<const int> group,
                   double* a_des) {
    const int nb = problem_.blocks();
    const int m = static_cast<int>(group.size());
    const int dim = m * nb;
    // The previous plan shifted by one step, projected back onto the blocks.
    for (int r = 0; r < m; ++r) {
      double* old = &plan_[static_cast<size_t>(group[r]) * nb];
      for (int b = 0; b + 1 < nb; ++b) {
        const int len = problem_.block_start(b + 1) - problem_.block_start(b);
        old[b] = ((len - 1) * old[b] + old[b + 1]) / len;
      }
    }
    // The group's cars are consecutive, so its plans are too (ICV-major); the
    // warm start fixes the HV neighbours' predicted onsets (hv_model).
    problem_.Build(view, group, &plan_[static_cast<size_t>(group[0]) * nb]);

    if (problem_.ZeroPlanIsOptimal()) {
      // No pair closes: F = 0 at z = 0, F >= 0 everywhere and the
      // regularization is 0 at z = 0, so the zero plan is the exact minimizer.
      for (int r = 0; r < m; ++r) {
        a_des[group[r]] = 0.0;
        std::fill_n(&plan_[static_cast<size_t>(group[r]) * nb], nb, 0.0);
      }
      return;
    }

    if (solve_observer) {
      previous_.assign(&plan_[static_cast<size_t>(group[0]) * nb],
                       &plan_[static_cast<size_t>(group[0]) * nb] + dim);
    }
    problem_.Bounds(&lower_, &upper_);
    z_.resize(dim);
    for (int r = 0; r < m; ++r) {
      for (int b = 0; b < nb; ++b) {
        const int k = r * nb + b;
        z_[k] = std::clamp(plan_[static_cast<size_t>(group[r]) * nb + b],
                           lower_[k], upper_[k]);
      }
    }

    bool ok =
        solver_.Solve(problem_, lower_, upper_, &z_, &counters_.evaluations);
    ++counters_.solves;
    for (int k = 0; ok && k < dim; ++k) {
      ok = std::isfinite(z_[k]) && z_[k] >= lower_[k] && z_[k] <= upper_[k];
    }

    for (int r = 0; r < m; ++r) {
      const int i = group[r];
      if (ok) {
        std::copy_n(&z_[r * nb], nb, &plan_[static_cast<size_t>(i) * nb]);
        a_des[i] = z_[r * nb];  // the first step of the plan (receding horizon)
      } else {
        a_des[i] = SdCommand(params_, MakeLaneView(view, i));
        ++counters_.fallbacks;
      }
      assert(std::isfinite(a_des[i]));
    }
    if (solve_observer) {
      solve_observer({&view, group, previous_.data(), !ok},
                     solve_observer_context);
    }
  }

  const Params& params_;
  TkedProblem problem_;
  TkedStepSolver solver_;
  SolverCounters counters_;
  std::vector<double> plan_;  // per car index: the last plan's blocks [m/s^2]
  std::vector<double> z_, lower_, upper_;
  std::vector<double> previous_;  // the shifted previous plan, when observed
};

}  // namespace

void SetTkedSolveObserver(TkedSolveObserver observer, void* context) {
  solve_observer = observer;
  solve_observer_context = context;
}

std::unique_ptr<Controller> MakeTkedController(const Params& params) {
  return std::make_unique<TkedController>(params);
}

}  // namespace simcore
