// platoonlab backup --db FILE --out FILE: a consistent copy of a database,
// also while `platoonlab serve` is running on it.
#include <iostream>

#include "cli/args.h"
#include "cli/commands.h"
#include "store/backup.h"

namespace platoonlab::cli {

int BackupCommand(int argc, char** argv) {
  Args args({"--db", "--out"}, {});
  if (!args.Parse(argc, argv, 2)) return UsageError("backup", args.error());
  if (!args.Has("--db"))
    return UsageError("--db", "is required (the server's SQLite file)");
  if (!args.Has("--out"))
    return UsageError("--out", "is required (the file to write the copy to)");
  store::BackupResult result;
  const simcore::Status s =
      store::BackupDatabase(args.Get("--db"), args.Get("--out"), &result);
  if (!s.ok()) {
    std::cerr << "platoonlab: " << s.field() << ": " << s.message() << "\n";
    return s.code() == simcore::Status::Code::kInvalidArgument ? kExitUsage
                                                               : kExitFailure;
  }
  std::cout << "platoonlab: backed up " << args.Get("--db") << " to "
            << args.Get("--out") << " (" << result.bytes
            << " bytes, schema version " << result.schema_version << ")\n";
  return kExitOk;
}

}  // namespace platoonlab::cli
