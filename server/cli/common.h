// Pieces shared by the subcommands.
#ifndef PLATOONLAB_CLI_COMMON_H_
#define PLATOONLAB_CLI_COMMON_H_

#include <string>

#include "cli/args.h"
#include "simcore/params.h"

namespace platoonlab::cli {

// Applies every --set key=value, then validates the whole configuration. On a
// problem prints it (naming the key, the value and the range) and returns
// false.
// --lead-profile FILE.csv too, where the command takes it.
bool ApplySets(const Args& args, simcore::Params* params);
// The lead's profile from a CSV of t_s,a_mps2 lines (a header line
// "t_s,a_mps2" and '#' comments allowed; at most 1 MiB and
// simcore::kMaxLeadProfilePoints points). On a problem prints it (the line and
// what is wrong) and returns false; params is then unchanged.
bool ReadLeadProfileCsv(const std::string& path, simcore::Params* params);

// Writes `text` to FILE, or to stdout for "-". False (message printed) on
// error.
bool WriteOutput(const std::string& path, const std::string& text,
                 const std::string& option);

}  // namespace platoonlab::cli

#endif  // PLATOONLAB_CLI_COMMON_H_
