#include "cli/common.h"

#include <sys/stat.h>

#include <fstream>
#include <iostream>

#include "simcore/param_registry.h"

namespace platoonlab::cli {

bool ApplySets(const Args& args, simcore::Params* params) {
  for (const std::string& kv : args.All("--set")) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) {
      UsageError("--set",
                 "'" + kv + "' is not key=value (keys: platoonlab params)");
      return false;
    }
    simcore::Status s =
        simcore::SetParamFromText(*params, kv.substr(0, eq), kv.substr(eq + 1));
    if (!s.ok()) {
      UsageError("--set " + s.field(), s.message());
      return false;
    }
  }
  simcore::Status s = simcore::ValidateParams(*params);
  if (!s.ok()) {
    UsageError("--set " + s.field(), s.message());
    return false;
  }
  return true;
}

bool WriteOutput(const std::string& path, const std::string& text,
                 const std::string& option) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    return static_cast<bool>(std::cout);
  }
  // A device, pipe, symbolic link or other special file (/dev/null,
  // /dev/stdout) is written in place, never renamed over; a regular file is
  // replaced atomically (write aside, then rename), so a reader never sees half
  // a document.
  struct stat st;
  if (lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      std::cerr << "platoonlab: " << option << ": cannot write '" << path
                << "'\n";
      return false;
    }
    return true;
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) {
      std::cerr << "platoonlab: " << option << ": cannot write '" << path
                << "'\n";
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::cerr << "platoonlab: " << option << ": cannot write '" << path
              << "'\n";
    return false;
  }
  return true;
}

}  // namespace platoonlab::cli
