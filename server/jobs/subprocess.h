// Runs a command (argv, no shell) and collects its output, for the cluster
// executor's sbatch/squeue/scancel. Bounded in time and output size.
#ifndef PLATOONLAB_JOBS_SUBPROCESS_H_
#define PLATOONLAB_JOBS_SUBPROCESS_H_

#include <chrono>
#include <string>
#include <vector>

#include "simcore/status.h"

namespace platoonlab::jobs {

struct CommandResult {
  int exit_code = -1;  // -1: did not exit normally (signal, timeout)
  std::string out, err;
};

// IoError when the command cannot be started; a command past `timeout` is
// killed (exit_code -1). Output beyond 16 MiB per stream is dropped.
simcore::Status RunProgram(const std::vector<std::string>& argv,
                           std::chrono::milliseconds timeout,
                           CommandResult* result);

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_SUBPROCESS_H_
