// What the Slurm executor writes for and reads from Slurm's commands: the
// array task's shell script (quoting), the --slurm-account map, squeue's
// lines and its job states.
#ifndef PLATOONLAB_JOBS_SLURM_CLI_H_
#define PLATOONLAB_JOBS_SLURM_CLI_H_

#include <map>
#include <string>
#include <utility>

namespace platoonlab::jobs {

// 'text' for /bin/sh, single quotes inside kept.
std::string ShellQuote(const std::string& text);
// Leading and trailing white space removed.
std::string Trim(std::string text);

// Parses --slurm-account: "ACCOUNT" for every owner, or
// "owner=account,...[,*=account]"; false with `error` set when malformed.
bool ParseAccountMap(const std::string& text,
                     std::map<std::string, std::string>* out,
                     std::string* error);
// The owner's account under the map ("*" for the others); empty: none.
std::string AccountFor(const std::map<std::string, std::string>& accounts,
                       const std::string& owner);

// Where an array task is, from squeue's state word.
enum class SqueueState {
  kPending,  // PENDING, CONFIGURING, SUSPENDED, REQUEUED, ...
  kRunning,  // RUNNING, COMPLETING
};
SqueueState ParseSqueueState(const std::string& word);

// `squeue --noheader --array --format=%i|%T|%j` -> job name -> {array index
// -> (job id, state)}, for the job names that start with `prefix`.
using SqueueSnapshot =
    std::map<std::string, std::map<int, std::pair<std::string, SqueueState>>>;
void ParseSqueue(const std::string& out, const std::string& prefix,
                 SqueueSnapshot* snapshot);

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_SLURM_CLI_H_
