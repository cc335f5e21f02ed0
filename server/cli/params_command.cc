// platoonlab params: every model parameter with unit, default, range,
// description. A range longer than its column (a long choice list, such as
// tked.algorithm's) wraps within the column, so that it never runs into the
// description.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/commands.h"
#include "simcore/param_registry.h"

namespace platoonlab::cli {
namespace {

constexpr size_t kRangeWidth = 28;  // the column, two spaces before the next

// `text` cut at spaces into lines of at most width - 2 characters (a single
// word longer than that stays whole on its line).
std::vector<std::string> WrapList(const std::string& text, size_t width) {
  std::vector<std::string> lines;
  std::string line;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t space = text.find(' ', start);
    const bool last = space == std::string::npos;
    const std::string word =
        text.substr(start, last ? std::string::npos : space - start);
    if (!line.empty() && line.size() + 1 + word.size() > width - 2) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    if (last) break;
    start = space + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace

int ParamsCommand(int argc, char** argv) {
  Args args({}, {});
  if (!args.Parse(argc, argv, 2)) return UsageError("params", args.error());
  size_t key_width = 34;
  for (const simcore::ParamInfo& p : simcore::ParamRegistry())
    key_width = std::max(key_width, p.key.size() + 2);
  std::cout << std::left << std::setw(static_cast<int>(key_width)) << "key"
            << std::setw(11) << "unit" << std::setw(10) << "default"
            << std::setw(kRangeWidth) << "range"
            << "description\n";
  for (const simcore::ParamInfo& p : simcore::ParamRegistry()) {
    const std::vector<std::string> range = WrapList(p.RangeText(), kRangeWidth);
    const std::string def = p.FormatValue(p.DefaultValue());
    std::cout << std::setw(static_cast<int>(key_width)) << p.key
              << std::setw(11) << p.unit << std::setw(10) << def;
    // A default longer than its column (2/3 s) keeps one space after it.
    if (def.size() >= 10) std::cout << ' ';
    std::cout << std::setw(kRangeWidth) << range[0] << p.description << "\n";
    for (size_t i = 1; i < range.size(); ++i) {
      std::cout << std::string(key_width + 21, ' ') << range[i] << "\n";
    }
  }
  return kExitOk;
}

}  // namespace platoonlab::cli
