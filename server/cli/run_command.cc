// platoonlab run: a study on the command line.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string_view>
#include <thread>

#include "api/summary_json.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "jobs/chunk.h"
#include "jobs/local_runner.h"
#include "simcore/engine.h"
#include "simcore/format.h"
#include "store/migrations.h"
#include "store/study_store.h"
#include "study/clock.h"
#include "study/cost_model.h"
#include "study/study_row.h"
#include "study/study_spec.h"

namespace platoonlab::cli {
namespace {

using Clock = std::chrono::steady_clock;

// A progress bar on a terminal; one final line otherwise.
class Progress {
 public:
  Progress() : tty_(isatty(STDERR_FILENO) != 0), start_(Clock::now()) {}

  void Update(int64_t done, int64_t total) {
    if (!tty_) return;
    const double s = Seconds();
    const double rate = s > 0 ? done / s : 0.0;
    const double eta = rate > 0 ? (total - done) / rate : 0.0;
    const int width = 30;
    const int filled = total ? static_cast<int>(width * done / total) : width;
    std::fprintf(
        stderr, "\r[%s%s] %lld/%lld iterations  %.0f it/s  ETA %.0f s ",
        std::string(filled, '#').c_str(),
        std::string(width - filled, ' ').c_str(), static_cast<long long>(done),
        static_cast<long long>(total), rate, eta);
    std::fflush(stderr);
  }

  void Finish(int64_t total) {
    const double s = Seconds();
    if (tty_) std::fprintf(stderr, "\n");
    std::fprintf(stderr,
                 "platoonlab: %lld iterations in %.2f s (%.0f iterations/s)\n",
                 static_cast<long long>(total), s, s > 0 ? total / s : 0.0);
  }

 private:
  double Seconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  bool tty_;
  Clock::time_point start_;
};

std::string Fixed(const std::optional<double>& v, int digits) {
  if (!v) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << *v;
  return o.str();
}

void PrintTable(const std::vector<simcore::SummaryPoint>& points,
                const study::StudySpec& spec) {
  // The first column fits the longest name of the study, two spaces after
  // (6 for the paper's four, as before the longer names).
  size_t alg_width = 6;
  for (const auto& p : points) {
    alg_width = std::max(
        alg_width,
        std::string_view(simcore::AlgorithmName(p.algorithm)).size() + 2);
  }
  const int aw = static_cast<int>(alg_width);
  std::cout << std::left << std::setw(aw) << "alg" << std::setw(6) << "mpr"
            << std::setw(11) << "iterations" << std::setw(26)
            << "crash_rate [95% CI]" << std::setw(10) << "P(crash)"
            << std::setw(14) << "kJ/crash" << std::setw(14) << "kJ/iteration"
            << "fallbacks\n";
  const size_t n_mprs = spec.mprs.size();
  const size_t grid =
      n_mprs * static_cast<size_t>(study::SweepPoints(spec.sweep));
  for (size_t i = 0; i < points.size(); ++i) {
    const simcore::SummaryPoint& p = points[i];
    const std::string rate = Fixed(p.crash_rate, 4) + " [" +
                             Fixed(p.crash_rate_ci95.lo, 4) + ", " +
                             Fixed(p.crash_rate_ci95.hi, 4) + "]";
    std::cout << std::setw(aw) << simcore::AlgorithmName(p.algorithm)
              << std::setw(6) << Fixed(p.mpr, 2) << std::setw(11)
              << p.iterations << std::setw(26) << rate << std::setw(10)
              << Fixed(p.any_crash_probability, 3) << std::setw(14)
              << Fixed(p.energy_per_crash_mean_kj, 1) << std::setw(14)
              << Fixed(p.mean_energy_loss_per_iteration_kj, 2)
              << p.solver_fallbacks;
    for (const auto& [key, value] : study::SweepValuesAt(
             spec.sweep, static_cast<int64_t>((i % grid) / n_mprs)))
      std::cout << "  " << key << "=" << simcore::FormatNumber(value);
    std::cout << "\n";
  }
}

}  // namespace

int RunCommand(int argc, char** argv) {
  Args args({"--algorithms", "--mpr", "--iterations", "--seed", "--threads",
             "--chunk", "--set", "--json", "--json-schema", "--db", "--name",
             "--lead-profile", "--sweep"},
            {}, {"--set", "--sweep"});
  if (!args.Parse(argc, argv, 2)) return UsageError("run", args.error());

  study::StudySpec spec;
  spec.name = args.Get("--name");
  simcore::Status s = study::ParseAlgorithmList(
      args.Get("--algorithms", "SD,DB,SMC"), "--algorithms", &spec.algorithms);
  if (!s.ok()) return UsageError(s.field(), s.message());
  s = study::ParseMprText(args.Get("--mpr", "0:1:0.1"), "--mpr", &spec.mprs);
  if (!s.ok()) return UsageError(s.field(), s.message());
  long long iterations = 1000, seed = 42, chunk = 64;
  // --json-schema 2: platoonlab.summary/2 (with the safety measures).
  long long json_schema = api::kSummarySchemaMin;
  long long threads = std::max(1u, std::thread::hardware_concurrency());
  if (!ParseIntOption(args, "--iterations", 1, study::kMaxIterationsPerPoint,
                      &iterations) ||
      !ParseIntOption(args, "--seed", 0, study::kMaxSeed, &seed) ||
      !ParseIntOption(args, "--threads", 1, 256, &threads) ||
      !ParseIntOption(args, "--chunk", 1, 1 << 20, &chunk) ||
      !ParseIntOption(args, "--json-schema", api::kSummarySchemaMin,
                      api::kSummarySchemaMax, &json_schema)) {
    return kExitUsage;
  }
  spec.iterations = iterations;
  spec.seed = seed;
  spec.params = study::StudyDefaults(spec.algorithms);
  if (!ApplySets(args, &spec.params)) return kExitUsage;
  s = study::CheckIcvPositions(spec.params, spec.mprs);
  if (!s.ok()) return UsageError("--set " + s.field(), s.message());
  for (const std::string& text : args.All("--sweep")) {
    study::SweepAxis axis;
    s = study::ParseSweepText(text, "--sweep", &axis);
    if (!s.ok()) return UsageError(s.field(), s.message());
    spec.sweep.push_back(std::move(axis));
  }
  s = study::CheckSweep(spec.sweep, spec.params, "--sweep");
  if (!s.ok()) return UsageError(s.field(), s.message());
  // The server's admission figures, before a run that may take long (the CLI
  // refuses nothing: its user owns the machine).
  const study::CostEstimate cost = study::EstimateCost(spec);
  if (cost.core_seconds >= 1.0) {
    std::cerr << "platoonlab: " << study::DescribeCost(cost) << "\n";
  }

  // Everything is valid: only now is anything written. The records go through
  // the server's own store, so a CLI study is a study like any other: rows,
  // chunk ledger and progress (a server opened on the file would resume it).
  std::unique_ptr<store::StudyStore> db;
  int64_t study_id = 0;
  auto db_error = [](const simcore::Status& status) {
    std::cerr << "platoonlab: --db: " << status.message() << "\n";
    return kExitFailure;
  };
  if (args.Has("--db")) {
    store::Connection conn;
    s = store::Connection::Open(args.Get("--db"), /*create=*/true, &conn);
    if (s.ok()) s = store::Migrate(conn);
    if (!s.ok()) return db_error(s);
    db = std::make_unique<store::StudyStore>(std::move(conn));
    store::Transaction tx(db->connection());
    bool changed = false;
    s = tx.Begin();
    if (s.ok())
      s = db->InsertStudy(study::NewStudyRow(spec, "cli", study::NowUtc()),
                          &study_id);
    if (s.ok()) s = db->MarkRunning(study_id, study::NowUtc(), &changed);
    if (s.ok()) s = tx.Commit();
    if (!s.ok()) return db_error(s);
  }

  // Which engine runs each algorithm (docs/model.md section 12).
  {
    // Those the batched engine models take its path: a vector path, or the
    // scalar reference where the CPU has no AVX2.
    std::string batched, scalar;
    for (simcore::Algorithm a : spec.algorithms) {
      std::string& list =
          simcore::BatchedEngineRuns(spec.params, a) ? batched : scalar;
      list += (list.empty() ? "" : ", ");
      list += simcore::AlgorithmName(a);
    }
    std::cerr << "platoonlab: engine: ";
    if (!batched.empty()) {
      std::cerr << simcore::ActiveEngineName() << " for " << batched;
    }
    if (!scalar.empty()) {
      std::cerr << (batched.empty() ? "" : "; ") << "scalar for " << scalar;
    }
    std::cerr << "\n";
  }
  Progress progress;
  jobs::LocalRunOptions options;
  options.threads = static_cast<int>(threads);
  options.chunk_size = static_cast<int>(chunk);
  options.progress = [&](int64_t done, int64_t total) {
    progress.Update(done, total);
  };
  if (db) {
    options.sink = [&](const jobs::LocalPoint& point,
                       std::span<const simcore::IterationRecord> recs) {
      // The window's records are written where they are (no copy).
      store::ChunkWrite write =
          jobs::MakeChunkWrite(study_id, point.point_index, point.algorithm,
                               point.mpr_index, point.mpr, {});
      write.first = static_cast<int64_t>(recs.front().iteration);
      store::ChunkOutcome outcome;
      store::Transaction tx(db->connection());
      simcore::Status st = tx.Begin();
      if (st.ok()) st = db->CommitChunk(write, recs, study::NowUtc(), &outcome);
      return st.ok() ? tx.Commit() : st;
    };
  }
  std::vector<simcore::SummaryPoint> points;
  s = jobs::RunStudyLocally(spec, options, &points);
  const int64_t total = study::IterationsTotal(spec);
  if (!s.ok()) {
    std::cerr << "\nplatoonlab: " << s.ToString() << "\n";
    if (db) (void)db->MarkFailed(study_id, s.ToString(), study::NowUtc());
    return kExitFailure;
  }
  progress.Finish(total);
  if (db) {
    // The last chunk's commit marked the study successful.
    std::cerr << "platoonlab: records of study " << study_id << " in "
              << args.Get("--db") << "\n";
  }
  const std::string json_path = args.Get("--json");
  if (!json_path.empty()) {
    // A sweep study's points: algorithm-major over sweep points x MPRs.
    std::vector<api::SweepValues> sweep;
    const size_t n_mprs = spec.mprs.size();
    const size_t grid =
        n_mprs * static_cast<size_t>(study::SweepPoints(spec.sweep));
    for (size_t i = 0; i < points.size() && !spec.sweep.empty(); ++i) {
      sweep.push_back(study::SweepValuesAt(
          spec.sweep, static_cast<int64_t>((i % grid) / n_mprs)));
    }
    if (!WriteOutput(json_path,
                     api::SummaryText(spec.seed, spec.params, points, false,
                                      static_cast<int>(json_schema),
                                      spec.sweep.empty() ? nullptr : &sweep),
                     "--json")) {
      return kExitFailure;
    }
  }
  if (json_path != "-") PrintTable(points, spec);
  return kExitOk;
}

}  // namespace platoonlab::cli
