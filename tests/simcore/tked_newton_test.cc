// TKED's own solver (tked.algorithm = newton, docs/tked.md section 3) against
// NLopt's L-BFGS: on the corpus of recorded step problems
// (tests/simcore/tked_corpus.txt) and at study level; its Hessian against
// finite differences of the gradient.
#include "tked_newton.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "simcore/simulation.h"
#include "tked_controller.h"
#include "tked_corpus.h"
#include "tked_problem.h"

namespace simcore {
namespace {

using corpus::CorpusProblem;
using corpus::CorpusView;

// The corpus test's tolerances: newton's cost may exceed L-BFGS's by at most
// kCostRel of it plus kCostAbs [J/m] (both stop at a relative tolerance on
// their progress, so either can be a little above the other); its box-KKT
// residual, the projected gradient max_i |z_i - clamp(z_i - g_i)| taken
// relative to the problem's gradient scale max(1, J), at most kKkt or
// L-BFGS's own on the problem. Measured on the committed corpus (140
// problems): worst cost excess 1.2 % (one near-contact problem; 0.01 % on
// all others but one at 0.2 %), worst residual 0.16 (docs/tked.md section 3:
// near contact with an HV behind the run the Hessian is approximate and the
// solver stops on its progress, as NLopt does).
constexpr double kCostRel = 2e-2;
constexpr double kCostAbs = 1e-6;
constexpr double kKkt = 0.2;

struct Solved {
  bool ok = false;
  long long evaluations = 0;
  double cost = 0.0;
  std::vector<double> z, grad;
};

Solved Solve(const Params& params, const TkedProblem& problem,
             const std::vector<double>& warm, const std::vector<double>& lower,
             const std::vector<double>& upper) {
  TkedStepSolver solver(params);
  Solved s;
  s.z = warm;
  s.ok = solver.Solve(problem, lower, upper, &s.z, &s.evaluations);
  s.grad.resize(s.z.size());
  s.cost = problem.Cost(s.z.data(), s.grad.data());
  return s;
}

TEST(TkedNewtonCorpusTest, NeverWorseThanLbfgsAndSatisfiesBoxKkt) {
  const std::vector<CorpusProblem> problems =
      corpus::ReadCorpus(TKED_CORPUS_PATH);
  ASSERT_GE(problems.size(), 100u) << TKED_CORPUS_PATH;
  std::map<std::string, int> classes;
  int lbfgs_fallbacks = 0, newton_fallbacks = 0, max_dim = 0;
  double worst_excess = 0.0, worst_kkt = 0.0, worst_lbfgs_kkt = 0.0;
  for (const CorpusProblem& p : problems) {
    SCOPED_TRACE(p.label + " step " + std::to_string(p.step));
    Params params;
    ASSERT_TRUE(corpus::ProblemParams(p, &params));
    Params lbfgs = params, newton = params;
    lbfgs.tked.algorithm = TkedAlgorithm::kLbfgs;
    newton.tked.algorithm = TkedAlgorithm::kNewton;
    CorpusView cv(p);
    TkedProblem problem(params);
    problem.Build(cv.view, cv.group, p.previous_plan.data());
    ASSERT_EQ(static_cast<size_t>(problem.dimension()), p.previous_plan.size());
    max_dim = std::max(max_dim, problem.dimension());
    ASSERT_FALSE(problem.ZeroPlanIsOptimal());  // recorded after the screen
    std::vector<double> lower, upper;
    problem.Bounds(&lower, &upper);
    std::vector<double> warm = p.previous_plan;
    for (size_t k = 0; k < warm.size(); ++k)
      warm[k] = std::clamp(warm[k], lower[k], upper[k]);
    const Solved l = Solve(lbfgs, problem, warm, lower, upper);
    const Solved n = Solve(newton, problem, warm, lower, upper);
    ++classes[p.ProblemClass()];
    lbfgs_fallbacks += l.ok ? 0 : 1;
    newton_fallbacks += n.ok ? 0 : 1;
    // Newton converges on every recorded problem, the ones NLopt gives up on
    // included.
    EXPECT_TRUE(n.ok);
    for (size_t k = 0; k < n.z.size(); ++k) {
      ASSERT_GE(n.z[k], lower[k]);
      ASSERT_LE(n.z[k], upper[k]);
    }
    const double warm_cost = problem.Cost(warm.data(), nullptr);
    EXPECT_LE(n.cost, warm_cost);  // a descent method
    if (l.ok) {
      const double excess = n.cost - l.cost;
      worst_excess = std::max(worst_excess, excess / std::max(l.cost, 1e-300));
      EXPECT_LE(excess, kCostRel * std::abs(l.cost) + kCostAbs)
          << "newton " << n.cost << " lbfgs " << l.cost;
    }
    const double kkt = TkedNewtonSolver::ProjectedGradientNorm(
                           problem.dimension(), n.z.data(), n.grad.data(),
                           lower.data(), upper.data()) /
                       std::max(1.0, n.cost);
    worst_kkt = std::max(worst_kkt, kkt);
    // Where L-BFGS converged, its residual on the same problem; newton's is
    // within kKkt or no larger than that.
    double lbfgs_kkt = 0.0;
    if (l.ok) {
      lbfgs_kkt = TkedNewtonSolver::ProjectedGradientNorm(
                      problem.dimension(), l.z.data(), l.grad.data(),
                      lower.data(), upper.data()) /
                  std::max(1.0, l.cost);
      worst_lbfgs_kkt = std::max(worst_lbfgs_kkt, lbfgs_kkt);
    }
    EXPECT_LE(kkt, std::max(kKkt, lbfgs_kkt))
        << "cost " << n.cost << ", L-BFGS's residual " << lbfgs_kkt;
  }
  EXPECT_EQ(newton_fallbacks, 0);
  // The corpus covers what it claims: both readings, crash and no-crash
  // steps, near-contact gaps and long runs of ICVs.
  EXPECT_GT(classes["crash/near"], 0);
  EXPECT_GT(classes["nocrash/near"], 0);
  EXPECT_GT(classes["many"], 0);
  EXPECT_GE(max_dim, 8 * 4);
  std::printf(
      "corpus: %zu problems, largest dimension %d; L-BFGS fallbacks %d, newton "
      "%d; worst cost excess %.2e (relative), worst KKT residual %.2e\n",
      problems.size(), max_dim, lbfgs_fallbacks, newton_fallbacks, worst_excess,
      worst_kkt);
}

// The solver keeps storage and the last factor between solves (reused only
// for the same Hessian, free set and damping): a solve must come out the same
// bits whatever the solver solved before. One solver runs the corpus forward
// and then backward; each result equals a fresh solver's.
TEST(TkedNewtonCorpusTest, ASolveDoesNotDependOnTheSolversHistory) {
  const std::vector<CorpusProblem> problems =
      corpus::ReadCorpus(TKED_CORPUS_PATH);
  ASSERT_GE(problems.size(), 100u) << TKED_CORPUS_PATH;
  const Params defaults;
  TkedNewtonSolver shared(defaults.tked);
  std::vector<int> order(problems.size());
  for (size_t i = 0; i < problems.size(); ++i) order[i] = static_cast<int>(i);
  std::vector<int> backward(order.rbegin(), order.rend());
  order.insert(order.end(), backward.begin(), backward.end());
  int multi_step = 0;
  for (int i : order) {
    const CorpusProblem& p = problems[i];
    SCOPED_TRACE(p.label + " step " + std::to_string(p.step));
    Params params;
    ASSERT_TRUE(corpus::ProblemParams(p, &params));
    // The solver reads only these of its parameters.
    ASSERT_EQ(params.tked.max_evaluations, defaults.tked.max_evaluations);
    ASSERT_EQ(params.tked.ftol_rel, defaults.tked.ftol_rel);
    ASSERT_EQ(params.tked.xtol_rel, defaults.tked.xtol_rel);
    CorpusView cv(p);
    TkedProblem problem(params);
    problem.Build(cv.view, cv.group, p.previous_plan.data());
    std::vector<double> lower, upper;
    problem.Bounds(&lower, &upper);
    std::vector<double> warm = p.previous_plan;
    for (size_t k = 0; k < warm.size(); ++k)
      warm[k] = std::clamp(warm[k], lower[k], upper[k]);
    std::vector<double> z_fresh = warm, z_shared = warm;
    TkedNewtonSolver fresh(params.tked);
    const TkedNewtonResult a =
        fresh.Solve(problem, lower.data(), upper.data(), z_fresh.data());
    const TkedNewtonResult b =
        shared.Solve(problem, lower.data(), upper.data(), z_shared.data());
    EXPECT_EQ(a.evaluations, b.evaluations);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.cost, b.cost);
    for (size_t k = 0; k < z_fresh.size(); ++k)
      ASSERT_EQ(z_fresh[k], z_shared[k]);
    multi_step += a.iterations >= 2 ? 1 : 0;
  }
  // Solves that reuse a factor (a step after a full Newton step) are among
  // them.
  EXPECT_GT(multi_step, 10);
}

TEST(TkedNewtonCorpusTest, HessianIsSymmetricSemidefiniteOverTheExactGradient) {
  // Where no HV follows the run, the Gauss-Newton Hessian differs from the
  // exact one by sum 2 r Hess(r): small where the residuals are. Checked
  // loosely against finite differences of the gradient: symmetric, positive
  // semidefinite, and its diagonal of the same sign and order.
  const std::vector<CorpusProblem> problems =
      corpus::ReadCorpus(TKED_CORPUS_PATH);
  ASSERT_FALSE(problems.empty());
  int checked = 0;
  for (const CorpusProblem& p : problems) {
    Params params;
    ASSERT_TRUE(corpus::ProblemParams(p, &params));
    CorpusView cv(p);
    TkedProblem problem(params);
    problem.Build(cv.view, cv.group, p.previous_plan.data());
    const int n = problem.dimension();
    std::vector<double> lower, upper;
    problem.Bounds(&lower, &upper);
    std::vector<double> z = p.previous_plan, g(n), h(n * n);
    for (int k = 0; k < n; ++k) z[k] = std::clamp(z[k], lower[k], upper[k]);
    std::vector<double> g0(n);
    const double c0 = problem.Cost(z.data(), g0.data());
    const double c1 = problem.CostGradientHessian(z.data(), g.data(), h.data());
    ASSERT_EQ(c0, c1);
    for (int k = 0; k < n; ++k) ASSERT_EQ(g[k], g0[k]);  // the same gradient
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(h[i * n + i], 0.0);
      for (int j = 0; j < n; ++j)
        EXPECT_NEAR(h[i * n + j], h[j * n + i],
                    1e-9 * (std::abs(h[i * n + i]) + std::abs(h[j * n + j])));
    }
    // Positive semidefinite: v^T H v >= 0 for a few random v.
    std::mt19937_64 rng(checked);
    std::normal_distribution<double> normal;
    for (int t = 0; t < 5; ++t) {
      std::vector<double> v(n);
      for (double& x : v) x = normal(rng);
      double q = 0.0, scale = 0.0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          q += v[i] * h[j * n + i] * v[j];
          scale += std::abs(v[i] * h[j * n + i] * v[j]);
        }
      EXPECT_GE(q, -1e-9 * scale);
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(TkedNewtonCorpusTest, HessianIsExactWhereTheCostIsLocallySmooth) {
  // Between the kinks (a predicted stop, a gap crossing s_min, a pair that
  // starts or stops closing, a clamp of the HV model's command) every
  // predicted speed and gap is affine in the plan, and the Hessian is that of
  // the perspective terms composed with them: exact, the HV behind the run
  // included (its response to the last ICV's plan). A column of central
  // differences of the gradient that agrees with itself at two step sizes (no
  // kink within the stencil) must agree with the Hessian's column.
  const std::vector<CorpusProblem> problems =
      corpus::ReadCorpus(TKED_CORPUS_PATH);
  ASSERT_FALSE(problems.empty());
  int smooth_columns = 0, hv_behind_columns = 0;
  for (const CorpusProblem& p : problems) {
    SCOPED_TRACE(p.label + " step " + std::to_string(p.step));
    Params params;
    ASSERT_TRUE(corpus::ProblemParams(p, &params));
    CorpusView cv(p);
    TkedProblem problem(params);
    problem.Build(cv.view, cv.group, p.previous_plan.data());
    const int n = problem.dimension();
    const int behind = p.group_begin + p.group_size;
    const bool hv_behind =
        behind < static_cast<int>(p.cars.size()) &&
        p.cars[behind].type == VehicleType::kHV &&
        params.tked.hv_prediction == TkedHvPrediction::kHvModel;
    std::vector<double> lower, upper;
    problem.Bounds(&lower, &upper);
    std::vector<double> z = p.previous_plan, g(n), h(n * n);
    for (int k = 0; k < n; ++k) z[k] = std::clamp(z[k], lower[k], upper[k]);
    problem.CostGradientHessian(z.data(), g.data(), h.data());
    std::vector<double> zs, gp(n), gm(n), fd1(n), fd2(n), fwd(n), bwd(n);
    for (int k = 0; k < n; ++k) {
      auto column = [&](double step, std::vector<double>* fd) {
        zs = z;
        zs[k] = z[k] + step;
        problem.Cost(zs.data(), gp.data());
        zs[k] = z[k] - step;
        problem.Cost(zs.data(), gm.data());
        for (int i = 0; i < n; ++i) {
          (*fd)[i] = (gp[i] - gm[i]) / (2 * step);
          fwd[i] = (gp[i] - g[i]) / step;
          bwd[i] = (g[i] - gm[i]) / step;
        }
      };
      column(5e-5, &fd2);
      column(1e-4, &fd1);
      double scale = 1e-6, self = 0.0, sided = 0.0;
      for (int i = 0; i < n; ++i) {
        scale = std::max(scale, std::abs(fd1[i]));
        self = std::max(self, std::abs(fd1[i] - fd2[i]));
        sided = std::max(sided, std::abs(fwd[i] - bwd[i]));
      }
      // A kink within the stencil (the two step sizes disagree) or at the
      // plan itself (the one-sided slopes do).
      if (self > 1e-6 * scale || sided > 1e-3 * scale) continue;
      ++smooth_columns;
      // The last ICV's blocks are the ones the HV behind responds to.
      if (hv_behind && k >= n - problem.blocks()) ++hv_behind_columns;
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(h[k * n + i], fd1[i], 1e-4 * scale)
            << "column " << k << " row " << i;
    }
  }
  EXPECT_GT(smooth_columns, 100);
  EXPECT_GT(hv_behind_columns, 10);
  std::printf("Hessian: %d smooth columns checked, %d with an HV behind\n",
              smooth_columns, hv_behind_columns);
}

// Crash rate (crashes / (iterations x followers)) and mean energy loss per
// iteration, with their 95 % normal half-widths.
struct StudyFigures {
  double crash_rate = 0, crash_half = 0, energy = 0, energy_half = 0;
  long long solves = 0, fallbacks = 0, evaluations = 0;
};

StudyFigures RunStudy(const Params& params, double mpr, int iterations) {
  Simulator sim(params);
  StudyFigures f;
  double sum = 0, sum2 = 0;
  long long crashes = 0, followers = 0;
  for (int it = 0; it < iterations; ++it) {
    IterationRecord r;
    sim.Run(Algorithm::kTKED, mpr, 42, it, &r);
    crashes += r.crashes;
    followers += static_cast<long long>(r.layout.size());
    sum += r.energy_loss_j;
    sum2 += r.energy_loss_j * r.energy_loss_j;
    f.solves += r.solver_solves;
    f.fallbacks += r.solver_fallbacks;
    f.evaluations += r.solver_evaluations;
  }
  const double p = static_cast<double>(crashes) / followers;
  f.crash_rate = p;
  f.crash_half = 1.96 * std::sqrt(std::max(p * (1 - p), 1e-12) / followers);
  f.energy = sum / iterations;
  const double var = std::max(0.0, sum2 / iterations - f.energy * f.energy);
  f.energy_half = 1.96 * std::sqrt(var / iterations);
  return f;
}

TEST(TkedNewtonStudyTest, CrashRateAndEnergyWithinLbfgsConfidenceIntervals) {
  // 200 iterations at each of three MPRs under the defaults, the same
  // platoons for both solvers.
  for (double mpr : {0.3, 0.6, 0.9}) {
    SCOPED_TRACE("mpr " + std::to_string(mpr));
    Params lbfgs, newton;
    lbfgs.tked.algorithm = TkedAlgorithm::kLbfgs;
    newton.tked.algorithm = TkedAlgorithm::kNewton;
    const StudyFigures l = RunStudy(lbfgs, mpr, 200);
    const StudyFigures n = RunStudy(newton, mpr, 200);
    EXPECT_LE(std::abs(n.crash_rate - l.crash_rate), l.crash_half)
        << "newton " << n.crash_rate << " lbfgs " << l.crash_rate;
    EXPECT_LE(std::abs(n.energy - l.energy), l.energy_half)
        << "newton " << n.energy << " lbfgs " << l.energy;
    EXPECT_GT(n.solves, 0);
    // Fewer evaluations per solve than L-BFGS (the point of the solver).
    EXPECT_LT(static_cast<double>(n.evaluations) / n.solves,
              static_cast<double>(l.evaluations) / l.solves);
    std::printf(
        "MPR %.1f: crash rate newton %.4f lbfgs %.4f +- %.4f; energy/iteration "
        "newton %.0f lbfgs %.0f +- %.0f J; fallbacks %lld vs %lld; evaluations "
        "per solve %.2f vs %.2f\n",
        mpr, n.crash_rate, l.crash_rate, l.crash_half, n.energy, l.energy,
        l.energy_half, n.fallbacks, l.fallbacks,
        static_cast<double>(n.evaluations) / n.solves,
        static_cast<double>(l.evaluations) / l.solves);
  }
}

}  // namespace
}  // namespace simcore
