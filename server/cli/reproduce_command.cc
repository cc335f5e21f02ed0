// platoonlab reproduce: the paper's experiment design (DB, SD, SMC, TKED x MPR
// 0:1:0.1), its claims checked on the per-iteration records
// (study/claims.h), written as DIR/claims.json, DIR/report.md and
// DIR/report.html (docs/reproduction.md). --calibrate KEY first finds, by
// bisection on common random numbers, the value of KEY that brings the MPR-0
// crash rate to the paper's 0.44.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include "api/summary_json.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/report.h"
#include "jobs/local_runner.h"
#include "simcore/param_registry.h"
#include "study/build_info.h"
#include "study/claims.h"
#include "study/config_json.h"
#include "study/study_spec.h"

namespace platoonlab::cli {

namespace {

using Clock = std::chrono::steady_clock;

// The paper's all-HV crash rate ("reduces from 0.44", section III.A).
constexpr double kPaperMprZeroRate = 0.44;

class Bar {
 public:
  explicit Bar(int64_t total)
      : tty_(isatty(STDERR_FILENO) != 0), total_(total) {}
  void Update(int64_t done) {
    if (!tty_) return;
    const int width = 30;
    const int filled =
        total_ ? static_cast<int>(width * std::min(done, total_) / total_)
               : width;
    std::fprintf(stderr, "\r[%s%s] %lld/%lld iterations ",
                 std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(),
                 static_cast<long long>(done), static_cast<long long>(total_));
    std::fflush(stderr);
  }
  void Finish() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool tty_;
  int64_t total_;
};

struct RunResult {
  std::vector<simcore::SummaryPoint> summary;
  study::ClaimsInput claims;
};

// Runs `spec`, appending its summary points and per-iteration outcomes.
simcore::Status RunInto(const study::StudySpec& spec, int threads,
                        int64_t done_before, Bar* bar, RunResult* out) {
  const size_t first = out->claims.points.size();
  for (simcore::Algorithm a : spec.algorithms) {
    for (double m : spec.mprs) {
      out->claims.points.push_back({simcore::AlgorithmName(a), m, {}});
    }
  }
  jobs::LocalRunOptions options;
  options.threads = threads;
  // Each algorithm in its own chunk size (the catalogue's classes): the fast
  // ones in TKED's 8 left half of the batched engine's 16 lanes empty (1.8x
  // the time for SD, DB and SMC).
  options.chunk_size = 0;
  options.progress = [&](int64_t done, int64_t) {
    if (bar) bar->Update(done_before + done);
  };
  options.sink = [&](const jobs::LocalPoint& point,
                     std::span<const simcore::IterationRecord> recs) {
    auto& its = out->claims.points[first + point.point_index].iterations;
    for (const simcore::IterationRecord& r : recs)
      its.push_back(study::OutcomeOf(r));
    return simcore::Status::Ok();
  };
  std::vector<simcore::SummaryPoint> points;
  simcore::Status s = jobs::RunStudyLocally(spec, options, &points);
  if (!s.ok()) return s;
  out->summary.insert(out->summary.end(), points.begin(), points.end());
  return simcore::Status::Ok();
}

// The paper's design: DB, SD, SMC at `iterations`, TKED at `tked_iterations`.
simcore::Status RunDesign(const simcore::Params& params, int64_t iterations,
                          int64_t tked_iterations, int64_t seed, int threads,
                          bool show_progress, RunResult* out) {
  study::StudySpec fast, tked;
  fast.algorithms = {simcore::Algorithm::kDB, simcore::Algorithm::kSD,
                     simcore::Algorithm::kSMC};
  tked.algorithms = {simcore::Algorithm::kTKED};
  simcore::Status s = study::MprRange(0, 1, 0.1, "--mpr", &fast.mprs);
  if (!s.ok()) return s;
  tked.mprs = fast.mprs;
  fast.iterations = iterations;
  tked.iterations = tked_iterations;
  fast.seed = tked.seed = seed;
  fast.params = tked.params = params;
  out->claims.cars = params.platoon.n_vehicles;
  const int64_t total =
      study::IterationsTotal(fast) + study::IterationsTotal(tked);
  Bar bar(total);
  Bar* b = show_progress ? &bar : nullptr;
  s = RunInto(fast, threads, 0, b, out);
  if (s.ok()) s = RunInto(tked, threads, study::IterationsTotal(fast), b, out);
  bar.Finish();
  return s;
}

// The all-HV crash rate (MPR 0: no controller runs, so SD stands for all).
simcore::Status MprZeroRate(const simcore::Params& params, int64_t iterations,
                            int64_t seed, int threads, double* rate) {
  study::StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD};
  spec.mprs = {0.0};
  spec.iterations = iterations;
  spec.seed = seed;
  spec.params = params;
  jobs::LocalRunOptions options;
  options.threads = threads;
  std::vector<simcore::SummaryPoint> points;
  simcore::Status s = jobs::RunStudyLocally(spec, options, &points);
  if (!s.ok()) return s;
  *rate = points.at(0).crash_rate;
  return simcore::Status::Ok();
}

struct Calibration {
  std::string key;
  double value = 0;
  double rate = 0;
  int steps = 0;
  std::vector<std::pair<double, double>> trace;  // (value, rate)
};

// Bisection on common random numbers (the same seed and iterations at every
// trial value, so the rate is a deterministic, stepwise function of the
// value) over KEY's valid range, narrowed to a bracket found by doubling
// outwards from the default.
simcore::Status Calibrate(const std::string& key, simcore::Params* params,
                          int64_t iterations, int64_t seed, int threads,
                          Calibration* out) {
  const simcore::ParamInfo* info = simcore::FindParam(key);
  if (!info || info->kind != simcore::ParamKind::kReal) {
    return simcore::Status::InvalidArgument(
        "--calibrate", "'" + key +
                           "' is not a real-valued parameter (keys: "
                           "platoonlab params)");
  }
  out->key = key;
  auto rate_at = [&](double v, double* r) {
    simcore::Params p = *params;
    info->set(p, v);
    simcore::Status s = simcore::ValidateParams(p);
    if (!s.ok()) return s;
    s = MprZeroRate(p, iterations, seed, threads, r);
    if (s.ok()) out->trace.push_back({v, *r});
    return s;
  };
  const double v0 = info->get(*params);
  double r0 = 0;
  simcore::Status s = rate_at(v0, &r0);
  if (!s.ok()) return s;
  // Search direction: try a step up; the rate's slope tells where 0.44 lies.
  const double lo_lim = info->min_exclusive ? info->min + 1e-9 : info->min;
  const double hi_lim = info->max_exclusive ? info->max - 1e-9 : info->max;
  double step = std::max(std::fabs(v0) * 0.25, 1e-3);
  double up_rate = 0;
  const double v_up = std::min(hi_lim, v0 + step);
  s = rate_at(v_up, &up_rate);
  if (!s.ok()) return s;
  const bool rising = up_rate >= r0;  // rate increases with the value
  const bool go_up = (r0 < kPaperMprZeroRate) == rising;
  double a = v0, ra = r0, b = v0, rb = r0;
  for (int i = 0; i < 12; ++i) {
    b = go_up ? std::min(hi_lim, a + step) : std::max(lo_lim, a - step);
    s = rate_at(b, &rb);
    if (!s.ok()) return s;
    if ((ra - kPaperMprZeroRate) * (rb - kPaperMprZeroRate) <= 0) break;
    if (b == hi_lim || b == lo_lim) {
      return simcore::Status::InvalidArgument(
          "--calibrate", "no value of " + key + " in " + info->RangeText() +
                             " brings the MPR-0 crash rate to 0.44 (reached " +
                             std::to_string(rb) + ")");
    }
    a = b;
    ra = rb;
    step *= 2;
  }
  if ((ra - kPaperMprZeroRate) * (rb - kPaperMprZeroRate) > 0) {
    return simcore::Status::InvalidArgument(
        "--calibrate", "no bracket of 0.44 found for " + key);
  }
  // Bisection to a relative width of 1e-3 of the value.
  for (out->steps = 0; out->steps < 30; ++out->steps) {
    if (std::fabs(b - a) <= 1e-3 * std::max(std::fabs(a), 1e-3)) break;
    const double mid = 0.5 * (a + b);
    double rm = 0;
    s = rate_at(mid, &rm);
    if (!s.ok()) return s;
    if ((ra - kPaperMprZeroRate) * (rm - kPaperMprZeroRate) <= 0) {
      b = mid;
      rb = rm;
    } else {
      a = mid;
      ra = rm;
    }
  }
  const bool pick_a =
      std::fabs(ra - kPaperMprZeroRate) <= std::fabs(rb - kPaperMprZeroRate);
  out->value = pick_a ? a : b;
  out->rate = pick_a ? ra : rb;
  info->set(*params, out->value);
  return simcore::Status::Ok();
}

bool MakeDir(const std::string& dir) {
  if (mkdir(dir.c_str(), 0755) == 0) return true;
  struct stat st;
  return errno == EEXIST && stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

}  // namespace

int ReproduceCommand(int argc, char** argv) {
  Args args({"--iterations", "--tked-iterations", "--seed", "--threads",
             "--set", "--out", "--calibrate"},
            {}, {"--set"});
  if (!args.Parse(argc, argv, 2)) return UsageError("reproduce", args.error());
  long long iterations = 1000, tked_iterations = 1000, seed = 42;
  long long threads = std::max(1u, std::thread::hardware_concurrency());
  if (!ParseIntOption(args, "--iterations", 2, study::kMaxIterationsPerPoint,
                      &iterations) ||
      !ParseIntOption(args, "--tked-iterations", 2,
                      study::kMaxIterationsPerPoint, &tked_iterations) ||
      !ParseIntOption(args, "--seed", 0, study::kMaxSeed, &seed) ||
      !ParseIntOption(args, "--threads", 1, 256, &threads)) {
    return kExitUsage;
  }
  const std::string dir = args.Get("--out");
  if (dir.empty()) return UsageError("--out", "required: the output directory");
  simcore::Params params;
  if (!ApplySets(args, &params)) return kExitUsage;
  const std::string calibrate = args.Get("--calibrate");
  if (!calibrate.empty()) {
    const simcore::ParamInfo* info = simcore::FindParam(calibrate);
    if (!info || info->kind != simcore::ParamKind::kReal)
      return UsageError("--calibrate",
                        "'" + calibrate +
                            "' is not a real-valued parameter (keys: "
                            "platoonlab params)");
  }
  if (!MakeDir(dir)) {
    std::cerr << "platoonlab: --out: cannot create directory '" << dir << "'\n";
    return kExitFailure;
  }

  const auto start = Clock::now();
  study::Json calibration = nullptr;
  if (!calibrate.empty()) {
    Calibration c;
    simcore::Status s =
        Calibrate(calibrate, &params, iterations, seed, threads, &c);
    if (!s.ok()) {
      std::cerr << "platoonlab: " << s.ToString() << "\n";
      return kExitFailure;
    }
    calibration = {{"key", c.key},
                   {"value", c.value},
                   {"target_mpr0_crash_rate", kPaperMprZeroRate},
                   {"mpr0_crash_rate", c.rate},
                   {"iterations", iterations},
                   {"bisection_steps", c.steps}};
    study::Json trace = study::Json::array();
    for (const auto& [v, r] : c.trace) trace.push_back({v, r});
    calibration["trials"] = std::move(trace);
    std::cerr << "platoonlab: calibrated " << c.key << " = " << c.value
              << " (MPR-0 crash rate " << c.rate << ")\n";
  }

  if (!ReportHasFigures()) std::cerr << kNoFiguresWarning << "\n";
  RunResult result;
  simcore::Status s = RunDesign(params, iterations, tked_iterations, seed,
                                static_cast<int>(threads), true, &result);
  if (!s.ok()) {
    std::cerr << "platoonlab: " << s.ToString() << "\n";
    return kExitFailure;
  }
  study::Json claims = study::EvaluateClaims(result.claims);
  const double seconds =
      std::chrono::duration<double>(Clock::now() - start).count();
  study::Json provenance = {{"version", study::kVersion},
                            {"git_commit", study::GitCommitJson()},
                            {"seed", seed},
                            {"iterations", iterations},
                            {"tked_iterations", tked_iterations},
                            {"algorithms", {"DB", "SD", "SMC", "TKED"}},
                            {"mprs", "0:1:0.1"},
                            {"config", study::ConfigToJson(params)}};
  if (!calibration.is_null()) provenance["calibration"] = calibration;
  claims["provenance"] = std::move(provenance);

  const std::string summary =
      api::SummaryText(seed, params, result.summary, false);
  const ReportInput report{claims, study::Json::parse(summary), seconds};
  if (!WriteOutput(dir + "/claims.json", claims.dump(2) + "\n", "--out") ||
      !WriteOutput(dir + "/report.md", ReportMarkdown(report), "--out") ||
      !WriteOutput(dir + "/report.html", ReportHtml(report), "--out")) {
    return kExitFailure;
  }
  std::cerr << "platoonlab: " << (iterations * 33 + tked_iterations * 11)
            << " iterations in " << seconds << " s; wrote " << dir
            << "/claims.json, report.md, report.html\n";
  if (!ReportHasFigures()) std::cerr << kNoFiguresWarning << "\n";
  std::cout << ClaimsTableMarkdown(claims);
  return kExitOk;
}

}  // namespace platoonlab::cli
