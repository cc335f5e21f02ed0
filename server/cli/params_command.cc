// platoonlab params: every model parameter with unit, default, range,
// description.
#include <iomanip>
#include <iostream>
#include <string>

#include "cli/args.h"
#include "cli/commands.h"
#include "simcore/param_registry.h"

namespace platoonlab::cli {

int ParamsCommand(int argc, char** argv) {
  Args args({}, {});
  if (!args.Parse(argc, argv, 2)) return UsageError("params", args.error());
  std::cout << std::left << std::setw(34) << "key" << std::setw(11) << "unit"
            << std::setw(10) << "default" << std::setw(28) << "range"
            << "description\n";
  for (const simcore::ParamInfo& p : simcore::ParamRegistry()) {
    std::cout << std::setw(34) << p.key << std::setw(11) << p.unit
              << std::setw(10) << p.FormatValue(p.DefaultValue());
    // A default longer than its column (2/3 s) keeps one space after it.
    if (p.FormatValue(p.DefaultValue()).size() >= 10) std::cout << ' ';
    // A range longer than its column (a choice with many values) keeps its
    // line; the description goes under its own column on the next.
    const std::string range = p.RangeText();
    if (range.size() < 28) {
      std::cout << std::setw(28) << range << p.description << "\n";
    } else {
      std::cout << range << "\n"
                << std::string(34 + 11 + 10 + 28, ' ') << p.description << "\n";
    }
  }
  return kExitOk;
}

}  // namespace platoonlab::cli
