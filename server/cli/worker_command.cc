// platoonlab worker: runs one task file of a cluster executor's spool (the
// worker contract of docs/cluster.md). Writes result files and a completion
// marker into the spool, never into the database.
#include <exception>
#include <iostream>

#include "cli/args.h"
#include "cli/commands.h"
#include "jobs/spool.h"

namespace platoonlab::cli {

int WorkerCommand(int argc, char** argv) {
  Args args({"--spool", "--task"}, {"--quiet"});
  if (!args.Parse(argc, argv, 2)) return UsageError("worker", args.error());
  if (!args.Has("--spool")) return UsageError("--spool", "is required");
  if (!args.Has("--task")) return UsageError("--task", "is required");
  const std::string task = args.Get("--task");
  const bool quiet = args.Has("--quiet");
  simcore::Status s;
  try {
    s = jobs::spool::RunTask(args.Get("--spool"), task,
                             [quiet](const std::string& line) {
                               if (!quiet) std::cerr << line << "\n";
                             });
  } catch (const std::exception& e) {
    // The marker tells the server what is known; without one, a task that
    // left the queue counts as lost all the same.
    s = simcore::Status::Internal("worker", e.what());
    (void)jobs::spool::WriteFileAtomic(
        jobs::spool::MarkerPathOf(task),
        jobs::spool::MarkerToJson({"failed", s.ToString()}));
  }
  if (!s.ok()) {
    std::cerr << "platoonlab: worker: " << s.ToString() << "\n";
    // A task refused before anything was written.
    if (s.code() == simcore::Status::Code::kInvalidArgument) return kExitUsage;
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace platoonlab::cli
