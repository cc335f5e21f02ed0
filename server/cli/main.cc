// build/platoonlab: the command line of PlatoonLab.
#include <cstring>
#include <iostream>

#include "cli/commands.h"
#include "cli/serve_options.h"
#include "simcore/engine.h"

namespace {

constexpr const char* kUsageHead = R"(usage: platoonlab <command> [options]

commands:
  run      a study on the command line:
           run --algorithms SD,DB,SMC --mpr 0:1:0.1 --iterations 1000 --seed 42
               [--threads N] [--chunk N] [--set key=value ...] [--json FILE|-]
               [--json-schema 1|2] [--db FILE] [--lead-profile FILE.csv]
               [--sweep KEY=from:to:step|KEY=v1,v2,... (one or two)]
  trace    one iteration's trajectory as CSV:
           trace --algorithm SD --mpr 0.5 --iteration 17 --seed 42 [--set key=value ...]
                 [--csv FILE|-] [--lead-profile FILE.csv]
  reproduce  the paper's design (DB, SD, SMC, TKED x MPR 0:1:0.1), its claims checked:
           reproduce --out DIR [--iterations 1000] [--tked-iterations 1000] [--seed 42]
                     [--threads N] [--set key=value ...] [--calibrate KEY]
           writes DIR/claims.json, DIR/report.md, DIR/report.html
  sensitivity  each parameter moved -/+ a step on the same platoons, the paired change
           of the crash rate and the energy (docs/model.md, "Sensitivity"):
           sensitivity --algorithm SD --mpr 0.5 [--keys K1,K2,...|all] [--iterations 1000]
                       [--seed 42] [--threads N] [--set key=value ...] [--out DIR]
           writes DIR/sensitivity.json, DIR/sensitivity.html
  params   every model parameter: key, unit, default, range, description
  algorithms  every algorithm and human driver model of the catalogue: name, chunk size
           class, cost weight, parameters, description
)";

constexpr const char* kUsageTail =
    R"(  token    API tokens of a shared server (stored hashed; create prints the token last):
           token create --db FILE --user NAME [--admin] | token list --db FILE
           token revoke --db FILE --id N
  quota    an owner's stored-data quota, over serve's --max-stored-* (docs/api.md, "Quotas"):
           quota set --db FILE --user NAME [--studies N] [--mib M]
           quota show --db FILE [--user NAME]
  backup   a consistent copy of a database, also while it is being served:
           backup --db FILE --out FILE
  worker   one task of a cluster executor (run by the cluster, see docs/cluster.md):
           worker --spool DIR --task FILE [--quiet]
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace platoonlab::cli;
  if (argc < 2 || !std::strcmp(argv[1], "help") ||
      !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::cout << kUsageHead << ServeUsage() << kUsageTail;
    return argc < 2 ? 2 : 0;
  }
  // PLATOONLAB_SIMD forces the batched engine's instruction-set path.
  const simcore::Status simd = simcore::SelectSimdPathFromEnvironment();
  if (!simd.ok()) {
    std::cerr << "platoonlab: " << simd.field() << ": " << simd.message()
              << "\n";
    return 2;
  }
  const std::string command = argv[1];
  if (command == "run") return RunCommand(argc, argv);
  if (command == "trace") return TraceCommand(argc, argv);
  if (command == "params") return ParamsCommand(argc, argv);
  if (command == "algorithms") return AlgorithmsCommand(argc, argv);
  if (command == "reproduce") return ReproduceCommand(argc, argv);
  if (command == "sensitivity") return SensitivityCommand(argc, argv);
  if (command == "serve") return ServeCommand(argc, argv);
  if (command == "token") return TokenCommand(argc, argv);
  if (command == "backup") return BackupCommand(argc, argv);
  if (command == "quota") return QuotaCommand(argc, argv);
  if (command == "worker") return WorkerCommand(argc, argv);
  std::cerr << "platoonlab: unknown command '" << command
            << "' (valid: run, reproduce, sensitivity, trace, params, "
               "algorithms, serve, "
               "token, quota, backup, worker, help)\n";
  return 2;
}
