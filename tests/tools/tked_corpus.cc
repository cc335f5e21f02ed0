// TKED's step problems, recorded and timed (docs/tked.md section 3).
//
//   tked_corpus record OUT [ITERATIONS]
//     Runs TKED under NLopt's L-BFGS (the reference) at MPR 0.1..0.9 under
//     both readings (the defaults, and hv.brake_lights=actual with
//     tked.hv_prediction=open_loop), ITERATIONS (default 100) iterations each,
//     seed 42, and keeps per reading and MPR the hardest problems it meets:
//     the smallest closing gaps in iterations with and without a crash
//     (near), the longest runs of ICVs (many), every NLopt fallback (up to 3,
//     fallback) and a few drawn at random (plain). Writes the corpus
//     (tests/simcore/tked_corpus.txt is its output with the defaults).
//   tked_corpus bench CORPUS [REPEATS]
//     Solves every problem with newton and with lbfgs from the same warm
//     start, REPEATS (default 200) times each, and prints per problem class
//     and per dimension: problems, evaluations per solve, fallbacks, ns per
//     solve, the cost ratio.
//   tked_corpus crashes MPR ITERATIONS SEED [key=value...]
//     Runs TKED (2 threads) and explains every crash: from the state at the
//     step the lead's braking is first observable (k = 1), each car's stop at
//     its own maximum deceleration through the actuator lag (eq. (13)) against
//     the room the lead's stop leaves it (the lead's stop minus the lengths
//     and contact gaps of the cars ahead): negative slack = unavoidable by
//     physics whatever the plan; else a planning failure, with the
//     iteration's fallbacks to SD.
//   tked_corpus profile MPRS ITERATIONS [key=value...]
//     Runs TKED (tked.algorithm as set, default newton) and re-solves every
//     problem the controller meets with both solvers, timed: ns per solve by
//     dimension, evaluations and fallbacks, side by side.
#include "tked_corpus.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "simcore/models.h"
#include "simcore/param_registry.h"
#include "simcore/simulation.h"
#include "tked_controller.h"
#include "tked_problem.h"

namespace simcore::corpus {
namespace {

// The smallest gap of a closing pair of the window that has an ICV of the run
// in it (inf when none closes).
double ClosingGap(const TkedSolveObservation& o) {
  const StepView& v = *o.view;
  double best = INFINITY;
  for (int g : o.group) {
    for (int f : {g, g + 1}) {
      if (f < 1 || f >= v.n) continue;
      if (v.v_mps[f] <= v.v_mps[f - 1]) continue;
      best = std::min(
          best, BumperGap(v.x_m[f - 1], v.x_m[f], v.platoon->length_m[f - 1]));
    }
  }
  return best;
}

CorpusProblem Capture(const TkedSolveObservation& o, const std::string& label,
                      const std::string& settings, int blocks) {
  const StepView& v = *o.view;
  CorpusProblem p;
  p.label = label;
  p.settings = settings;
  p.step = v.step;
  const int first = o.group.front(), last = o.group.back();
  const int lo = std::max(0, first - 2), hi = std::min(v.n - 1, last + 1);
  for (int i = lo; i <= hi; ++i) {
    CorpusCar c;
    c.type = v.type[i];
    c.mass_kg = v.platoon->mass_kg[i];
    c.length_m = v.platoon->length_m[i];
    c.max_decel_mps2 = v.platoon->max_decel_mps2[i];
    c.x_m = v.x_m[i];
    c.v_mps = v.v_mps[i];
    c.a_mps2 = v.a_mps2[i];
    c.v_prev_mps = v.v_prev_mps ? v.v_prev_mps[i] : v.v_mps[i];
    c.cue_step = v.cue_step ? v.cue_step[i] : -1;
    c.brake_step = v.brake_step ? v.brake_step[i] : -1;
    p.cars.push_back(c);
  }
  p.group_begin = first - lo;
  p.group_size = static_cast<int>(o.group.size());
  p.previous_plan.assign(o.previous_plan,
                         o.previous_plan + p.group_size * blocks);
  return p;
}

struct Candidate {
  double score;  // larger = keep first
  CorpusProblem problem;
};

// Keeps the `k` largest scores.
void Offer(std::vector<Candidate>* list, size_t k, Candidate c) {
  if (list->size() < k) {
    list->push_back(std::move(c));
  } else {
    auto worst = std::min_element(list->begin(), list->end(),
                                  [](const Candidate& a, const Candidate& b) {
                                    return a.score < b.score;
                                  });
    if (c.score > worst->score) *worst = std::move(c);
  }
}

struct Recorder {
  std::string settings;
  int blocks = 4;
  std::mt19937_64 rng{42};
  // This iteration's candidates.
  std::vector<Candidate> near, many, fallback, plain;
};

void Observe(const TkedSolveObservation& o, void* context) {
  auto* r = static_cast<Recorder*>(context);
  const double gap = ClosingGap(o);
  if (std::isfinite(gap))
    Offer(&r->near, 2, {-gap, Capture(o, "near", r->settings, r->blocks)});
  Offer(&r->many, 2,
        {static_cast<double>(o.group.size()) +
             std::uniform_real_distribution<double>(0, 0.5)(r->rng),
         Capture(o, "many", r->settings, r->blocks)});
  if (o.fallback)
    Offer(&r->fallback, 3,
          {0.0, Capture(o, "fallback", r->settings, r->blocks)});
  Offer(&r->plain, 1,
        {std::uniform_real_distribution<double>(0, 1)(r->rng),
         Capture(o, "plain", r->settings, r->blocks)});
}

int Record(const std::string& out_path, int iterations) {
  struct Reading {
    const char* name;
    const char* settings;
  };
  const Reading readings[] = {
      {"default", ""},
      {"former", "hv.brake_lights=actual,tked.hv_prediction=open_loop"}};
  std::ofstream out(out_path);
  out << "# TKED step problems recorded by tests/tools/tked_corpus.cc record "
      << iterations
      << " (NLopt L-BFGS runs, seed 42): reading/mpr/crash|nocrash/class.\n";
  int written = 0;
  for (const Reading& reading : readings) {
    for (int tenth = 1; tenth <= 9; ++tenth) {
      CorpusProblem dummy;
      dummy.settings = reading.settings;
      Params params;
      ProblemParams(dummy, &params);
      params.tked.algorithm = TkedAlgorithm::kLbfgs;
      Simulator sim(params);
      Recorder rec;
      rec.settings = reading.settings;
      rec.blocks = std::clamp(
          params.tked.blocks, 1,
          std::max(1, static_cast<int>(std::lround(params.tked.horizon_s /
                                                   params.time.dt_s))));
      SetTkedSolveObserver(&Observe, &rec);
      // Per (crash, class) across the iterations.
      std::map<std::string, std::vector<Candidate>> kept;
      const size_t keep_near = 2, keep_many = 1, keep_fallback = 3,
                   keep_plain = 1;
      for (int it = 0; it < iterations; ++it) {
        rec.near.clear();
        rec.many.clear();
        rec.fallback.clear();
        rec.plain.clear();
        IterationRecord record;
        sim.Run(Algorithm::kTKED, tenth / 10.0, 42, it, &record);
        const std::string crash = record.crashes > 0 ? "crash" : "nocrash";
        for (Candidate& c : rec.near)
          Offer(&kept[crash + "/near"], keep_near, std::move(c));
        for (Candidate& c : rec.many)
          Offer(&kept["many"], keep_many, std::move(c));
        for (Candidate& c : rec.fallback)
          Offer(&kept[crash + "/fallback"], keep_fallback, std::move(c));
        for (Candidate& c : rec.plain)
          Offer(&kept[crash + "/plain"], keep_plain, std::move(c));
      }
      SetTkedSolveObserver(nullptr, nullptr);
      char mpr[16];
      std::snprintf(mpr, sizeof mpr, "mpr%.1f", tenth / 10.0);
      for (auto& [cls, list] : kept) {
        for (Candidate& c : list) {
          c.problem.label = std::string(reading.name) + "/" + mpr + "/" + cls;
          WriteProblem(out, c.problem);
          ++written;
        }
      }
      std::fprintf(stderr, "%s %s: %zu classes\n", reading.name, mpr,
                   kept.size());
    }
  }
  std::fprintf(stderr, "%d problems -> %s\n", written, out_path.c_str());
  return out ? 0 : 1;
}

struct Tally {
  int problems = 0;
  long long solves = 0, evaluations = 0, fallbacks = 0;
  double ns = 0.0;
  double worst_ratio = 0.0;  // newton cost / lbfgs cost - 1, the largest
};

void PrintTallies(const char* title, const std::map<std::string, Tally>& nt,
                  const std::map<std::string, Tally>& lt) {
  std::printf("\n%-28s %8s | %9s %9s %9s | %9s %9s %9s | %7s\n", title,
              "problems", "newton ns", "evals", "fallback", "lbfgs ns", "evals",
              "fallback", "speedup");
  for (const auto& [key, n] : nt) {
    const Tally& l = lt.at(key);
    const double nns = n.solves ? n.ns / n.solves : 0;
    const double lns = l.solves ? l.ns / l.solves : 0;
    std::printf("%-28s %8d | %9.0f %9.2f %9lld | %9.0f %9.2f %9lld | %6.1fx\n",
                key.c_str(), n.problems, nns,
                n.solves ? double(n.evaluations) / n.solves : 0, n.fallbacks,
                lns, l.solves ? double(l.evaluations) / l.solves : 0,
                l.fallbacks, nns > 0 ? lns / nns : 0);
  }
}

// This thread's CPU time [ns] (the machine may be shared: wall time would
// count other processes' turns).
double ThreadNs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

// Times `repeats` solves from the warm start; returns the last plan's cost.
double TimeSolves(TkedStepSolver& solver, const TkedProblem& problem,
                  const std::vector<double>& warm,
                  const std::vector<double>& lower,
                  const std::vector<double>& upper, int repeats, Tally* t,
                  bool* ok) {
  std::vector<double> z;
  long long evals = 0;
  const double start = ThreadNs();
  for (int r = 0; r < repeats; ++r) {
    z = warm;
    evals = 0;
    *ok = solver.Solve(problem, lower, upper, &z, &evals);
  }
  t->ns += (ThreadNs() - start) / repeats;
  t->solves += 1;
  t->evaluations += evals;
  t->fallbacks += *ok ? 0 : 1;
  return problem.Cost(z.data(), nullptr);
}

int Bench(const std::string& path, int repeats) {
  const std::vector<CorpusProblem> problems = ReadCorpus(path);
  if (problems.empty()) {
    std::fprintf(stderr, "no problems in %s\n", path.c_str());
    return 1;
  }
  std::map<std::string, Tally> n_class, l_class, n_dim, l_dim;
  for (const CorpusProblem& p : problems) {
    Params np, lp;
    ProblemParams(p, &np);
    lp = np;
    np.tked.algorithm = TkedAlgorithm::kNewton;
    lp.tked.algorithm = TkedAlgorithm::kLbfgs;
    CorpusView cv(p);
    TkedProblem problem(np);
    problem.Build(cv.view, cv.group, p.previous_plan.data());
    std::vector<double> lower, upper;
    problem.Bounds(&lower, &upper);
    std::vector<double> warm(p.previous_plan);
    for (size_t k = 0; k < warm.size(); ++k)
      warm[k] = std::clamp(warm[k], lower[k], upper[k]);
    TkedStepSolver newton(np), lbfgs(lp);
    char dim[24];
    std::snprintf(dim, sizeof dim, "dim %3d", problem.dimension());
    for (const std::string& key : {p.ProblemClass(), std::string(dim)}) {
      auto& nt = key == dim ? n_dim[key] : n_class[key];
      auto& lt = key == dim ? l_dim[key] : l_class[key];
      bool nok = false, lok = false;
      const double nc =
          TimeSolves(newton, problem, warm, lower, upper, repeats, &nt, &nok);
      const double lc =
          TimeSolves(lbfgs, problem, warm, lower, upper, repeats, &lt, &lok);
      ++nt.problems;
      ++lt.problems;
      if (std::getenv("TKED_CORPUS_VERBOSE") && key != dim) {
        TkedNewtonSolver solver(np.tked);
        std::vector<double> z = warm;
        const TkedNewtonResult r =
            solver.Solve(problem, lower.data(), upper.data(), z.data());
        std::printf(
            "%-40s dim %2d newton %.6g (%d evals, %d steps%s) lbfgs "
            "%.6g (%lld evals/solve) warm %.6g\n",
            p.label.c_str(), problem.dimension(), nc, r.evaluations,
            r.iterations, r.stalled ? ", stalled" : "", lc, lt.evaluations,
            problem.Cost(warm.data(), nullptr));
      }
      nt.worst_ratio = std::max(nt.worst_ratio, nc / std::max(lc, 1e-300) - 1);
    }
  }
  std::printf("corpus %s: %zu problems, %d repeats each\n", path.c_str(),
              problems.size(), repeats);
  PrintTallies("problem class", n_class, l_class);
  PrintTallies("dimension", n_dim, l_dim);
  return 0;
}

bool ParseSettings(int argc, char** argv, Params* params) {
  for (int i = 0; i < argc; ++i) {
    const std::string kv = argv[i];
    const size_t eq = kv.find('=');
    if (eq == std::string::npos ||
        !SetParamFromText(*params, kv.substr(0, eq), kv.substr(eq + 1)).ok()) {
      std::fprintf(stderr, "bad setting %s\n", kv.c_str());
      return false;
    }
  }
  return true;
}

// Distance to stop from (v, a) commanding a_des = -decel (eq. (13)).
double StopDistance(const Params& p, double v, double a, double decel) {
  CarState s{0.0, v, a};
  for (int k = 0; k < 100000 && s.v_mps > 0.0; ++k)
    Integrate(p.time.dt_s, p.kinematics.tau_s, -decel, &s);
  return s.x_m;
}

int Crashes(double mpr, int iterations, uint64_t seed, int argc, char** argv) {
  Params params;
  if (!ParseSettings(argc, argv, &params)) return 2;
  std::vector<IterationRecord> records(iterations);
  auto work = [&](int begin, int step) {
    Simulator sim(params);
    for (int it = begin; it < iterations; it += step)
      sim.Run(Algorithm::kTKED, mpr, seed, it, &records[it]);
  };
  std::thread other(work, 1, 2);
  work(0, 2);
  other.join();
  long long crashes = 0, solves = 0, fallbacks = 0;
  int unavoidable = 0, planning_fallback = 0, planning_plan = 0;
  std::printf(
      "iteration car  t[s]  impact[m/s] | v(1)[m/s] gap(1)[m] "
      "stop(1)[m] room[m] slack[m] | fallbacks | verdict\n");
  Simulator sim(params);
  for (int it = 0; it < iterations; ++it) {
    const IterationRecord& r = records[it];
    solves += r.solver_solves;
    fallbacks += r.solver_fallbacks;
    if (r.crash_records.empty()) continue;
    IterationRecord again;
    std::vector<TraceSample> trace;
    sim.Run(Algorithm::kTKED, mpr, seed, it, &again, &trace);
    const Platoon platoon = DrawPlatoon(params, seed, it);
    const int n = platoon.n;
    const int ke = 1;  // the lead's a(1) < 0: the brake event, seen by all
    auto at = [&](int k, int car) -> const TraceSample& {
      return trace[static_cast<size_t>(k) * n + car];
    };
    for (const CrashRecord& c : r.crash_records) {
      ++crashes;
      const int f = c.car - 1;  // index
      // The room: the lead's stop at its maximum deceleration, minus the
      // lengths and contact gaps of the cars ahead of car f.
      const TraceSample& lead = at(ke, 0);
      double room = lead.x_m + StopDistance(params, lead.v_mps, lead.a_mps2,
                                            platoon.max_decel_mps2[0]);
      for (int i = 0; i < f; ++i)
        room -= platoon.length_m[i] + params.crash.contact_gap_m;
      const TraceSample& me = at(ke, f);
      const double stop =
          StopDistance(params, me.v_mps, me.a_mps2, platoon.max_decel_mps2[f]);
      const double slack = room - (me.x_m + stop);
      const char* verdict;
      if (slack < 0.0) {
        verdict = "unavoidable (physics)";
        ++unavoidable;
      } else if (r.solver_fallbacks > 0) {
        verdict = "planning: fallback to SD";
        ++planning_fallback;
      } else {
        verdict = "planning: converged plan, not safe";
        ++planning_plan;
      }
      std::printf(
          "%9d %3d %5.1f %11.2f | %9.2f %9.2f %10.2f %7.2f %8.2f | "
          "%9d | %s\n",
          it, c.car, c.time_s, c.impact_speed_mps, me.v_mps, me.gap_m, stop,
          room - me.x_m, slack, r.solver_fallbacks, verdict);
    }
  }
  std::printf(
      "MPR %.2f, %d iterations, seed %llu: %lld crashes (%d "
      "unavoidable by physics, %d planning with a fallback to SD, %d "
      "planning with converged plans); %lld solves, %lld fallbacks\n",
      mpr, iterations, static_cast<unsigned long long>(seed), crashes,
      unavoidable, planning_fallback, planning_plan, solves, fallbacks);
  return 0;
}

struct Profiler {
  const Params* newton_params;
  const Params* lbfgs_params;
  std::map<int, Tally> newton, lbfgs;
  std::unique_ptr<TkedStepSolver> ns, ls;
  std::unique_ptr<TkedProblem> problem;
  std::vector<double> lower, upper, warm;
};

void Profile(const TkedSolveObservation& o, void* context) {
  auto* pr = static_cast<Profiler*>(context);
  pr->problem->Build(*o.view, o.group, o.previous_plan);
  pr->problem->Bounds(&pr->lower, &pr->upper);
  const int dim = pr->problem->dimension();
  pr->warm.assign(o.previous_plan, o.previous_plan + dim);
  for (int k = 0; k < dim; ++k)
    pr->warm[k] = std::clamp(pr->warm[k], pr->lower[k], pr->upper[k]);
  bool ok = false;
  TimeSolves(*pr->ns, *pr->problem, pr->warm, pr->lower, pr->upper, 1,
             &pr->newton[dim], &ok);
  if (!ok && std::getenv("TKED_CORPUS_VERBOSE")) {
    TkedNewtonSolver solver(pr->newton_params->tked);
    std::vector<double> z = pr->warm;
    const TkedNewtonResult r = solver.Solve(*pr->problem, pr->lower.data(),
                                            pr->upper.data(), z.data());
    std::printf(
        "newton fails: step %d dim %d: %d evaluations, %d steps, "
        "cost %.9g (warm %.9g)\n",
        o.view->step, dim, r.evaluations, r.iterations, r.cost,
        pr->problem->Cost(pr->warm.data(), nullptr));
  }
  TimeSolves(*pr->ls, *pr->problem, pr->warm, pr->lower, pr->upper, 1,
             &pr->lbfgs[dim], &ok);
  ++pr->newton[dim].problems;
  ++pr->lbfgs[dim].problems;
}

int ProfileRun(const std::string& mprs, int iterations, int argc, char** argv) {
  Params params;
  params.tked.algorithm = TkedAlgorithm::kNewton;
  for (int i = 0; i < argc; ++i) {
    const std::string kv = argv[i];
    const size_t eq = kv.find('=');
    if (eq == std::string::npos ||
        !SetParamFromText(params, kv.substr(0, eq), kv.substr(eq + 1)).ok()) {
      std::fprintf(stderr, "bad setting %s\n", kv.c_str());
      return 2;
    }
  }
  Params np = params, lp = params;
  np.tked.algorithm = TkedAlgorithm::kNewton;
  lp.tked.algorithm = TkedAlgorithm::kLbfgs;
  Profiler pr{&np,
              &lp,
              {},
              {},
              std::make_unique<TkedStepSolver>(np),
              std::make_unique<TkedStepSolver>(lp),
              std::make_unique<TkedProblem>(np),
              {},
              {},
              {}};
  Simulator sim(params);
  SetTkedSolveObserver(&Profile, &pr);
  std::vector<double> mpr_list;
  size_t start = 0;
  while (start <= mprs.size()) {
    const size_t comma = mprs.find(',', start);
    mpr_list.push_back(std::atof(mprs.substr(start, comma - start).c_str()));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  for (double mpr : mpr_list) {
    for (int it = 0; it < iterations; ++it) {
      IterationRecord record;
      sim.Run(Algorithm::kTKED, mpr, 42, it, &record);
    }
  }
  SetTkedSolveObserver(nullptr, nullptr);
  std::printf("%-10s %9s | %10s %7s %8s | %10s %7s %8s | %7s\n", "dimension",
              "solves", "newton ns", "evals", "fallback", "lbfgs ns", "evals",
              "fallback", "speedup");
  Tally nsum, lsum;
  for (const auto& [dim, n] : pr.newton) {
    const Tally& l = pr.lbfgs.at(dim);
    std::printf(
        "%-10d %9d | %10.0f %7.2f %8lld | %10.0f %7.2f %8lld | %6.1fx\n", dim,
        n.problems, n.ns / n.solves, double(n.evaluations) / n.solves,
        n.fallbacks, l.ns / l.solves, double(l.evaluations) / l.solves,
        l.fallbacks, l.ns / std::max(n.ns, 1.0));
    nsum.problems += n.problems;
    nsum.solves += n.solves;
    nsum.ns += n.ns;
    nsum.evaluations += n.evaluations;
    nsum.fallbacks += n.fallbacks;
    lsum.solves += l.solves;
    lsum.ns += l.ns;
    lsum.evaluations += l.evaluations;
    lsum.fallbacks += l.fallbacks;
  }
  std::printf("%-10s %9d | %10.0f %7.2f %8lld | %10.0f %7.2f %8lld | %6.1fx\n",
              "all", nsum.problems, nsum.ns / std::max(1LL, nsum.solves),
              double(nsum.evaluations) / std::max(1LL, nsum.solves),
              nsum.fallbacks, lsum.ns / std::max(1LL, lsum.solves),
              double(lsum.evaluations) / std::max(1LL, lsum.solves),
              lsum.fallbacks, lsum.ns / std::max(nsum.ns, 1.0));
  return 0;
}

}  // namespace
}  // namespace simcore::corpus

int main(int argc, char** argv) {
  using namespace simcore::corpus;
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "record" && argc >= 3)
    return Record(argv[2], argc > 3 ? std::atoi(argv[3]) : 100);
  if (cmd == "bench" && argc >= 3)
    return Bench(argv[2], argc > 3 ? std::atoi(argv[3]) : 200);
  if (cmd == "crashes" && argc >= 5)
    return Crashes(std::atof(argv[2]), std::atoi(argv[3]),
                   std::strtoull(argv[4], nullptr, 10), argc - 5, argv + 5);
  if (cmd == "profile" && argc >= 4)
    return ProfileRun(argv[2], std::atoi(argv[3]), argc - 4, argv + 4);
  std::fprintf(stderr,
               "usage: tked_corpus record OUT [ITERATIONS]\n"
               "       tked_corpus bench CORPUS [REPEATS]\n"
               "       tked_corpus crashes MPR ITERATIONS SEED [key=value...]\n"
               "       tked_corpus profile MPR[,MPR...] ITERATIONS "
               "[key=value...]\n");
  return 2;
}
