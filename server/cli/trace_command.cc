// platoonlab trace: the full trajectory of one iteration, recomputed.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "simcore/simulation.h"
#include "study/study_spec.h"

namespace platoonlab::cli {

int TraceCommand(int argc, char** argv) {
  Args args({"--algorithm", "--mpr", "--iteration", "--seed", "--set", "--csv",
             "--lead-profile"},
            {}, {"--set"});
  if (!args.Parse(argc, argv, 2)) return UsageError("trace", args.error());
  simcore::Algorithm algorithm;
  simcore::Status s = study::CheckAlgorithmName(args.Get("--algorithm", "SD"),
                                                "--algorithm", &algorithm);
  if (!s.ok()) return UsageError(s.field(), s.message());
  std::vector<double> mprs;
  s = study::ParseMprText(args.Get("--mpr", "0.5"), "--mpr", &mprs);
  if (!s.ok()) return UsageError(s.field(), s.message());
  if (mprs.size() != 1)
    return UsageError("--mpr", "trace takes one MPR in [0, 1]");
  long long iteration = 0, seed = 42;
  if (!ParseIntOption(args, "--iteration", 0, study::kMaxIterationsPerPoint - 1,
                      &iteration) ||
      !ParseIntOption(args, "--seed", 0, study::kMaxSeed, &seed)) {
    return kExitUsage;
  }
  simcore::Params params;
  if (!ApplySets(args, &params)) return kExitUsage;

  simcore::Simulator sim(params);
  simcore::IterationRecord record;
  std::vector<simcore::TraceSample> trace;
  sim.Run(algorithm, mprs[0], static_cast<uint64_t>(seed),
          static_cast<uint64_t>(iteration), &record, &trace);

  std::string csv = "t_s,car,type,x_m,v_mps,a_mps2,a_des_mps2,gap_m,crash\n";
  char line[256];
  for (const simcore::TraceSample& t : trace) {
    char gap[32] = "";
    if (!std::isnan(t.gap_m)) std::snprintf(gap, sizeof gap, "%.6f", t.gap_m);
    std::snprintf(line, sizeof line, "%.1f,%d,%s,%.6f,%.6f,%.6f,%.6f,%s,%d\n",
                  t.t_s, t.car, simcore::VehicleTypeName(t.type), t.x_m,
                  t.v_mps, t.a_mps2, t.a_des_mps2, gap, t.crash ? 1 : 0);
    csv += line;
  }
  if (!WriteOutput(args.Get("--csv", "-"), csv, "--csv")) return kExitFailure;
  std::cerr << "platoonlab: " << simcore::AlgorithmName(algorithm) << " mpr "
            << mprs[0] << " iteration " << iteration << ": layout "
            << record.layout << ", " << record.crashes << " recorded crashes, "
            << record.steps << " steps\n";
  return kExitOk;
}

}  // namespace platoonlab::cli
