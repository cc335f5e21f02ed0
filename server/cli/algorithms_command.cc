// platoonlab algorithms: the catalogue (simcore/catalogue.h): every ICV
// algorithm with its chunk size class, cost weight, parameters and
// description, then every human driver model (the values of hv.model).
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <string>
#include <string_view>

#include "cli/args.h"
#include "cli/commands.h"
#include "jobs/chunk.h"
#include "simcore/catalogue.h"
#include "simcore/format.h"

namespace platoonlab::cli {

int AlgorithmsCommand(int argc, char** argv) {
  Args args({}, {});
  if (!args.Parse(argc, argv, 2)) return UsageError("algorithms", args.error());
  const simcore::Params defaults;
  // The columns fit the longest name and parameter list, two spaces after.
  size_t name_width = 6, params_width = 14;
  for (const simcore::AlgorithmInfo& a : simcore::AlgorithmCatalogue()) {
    name_width = std::max(name_width, std::string_view(a.name).size() + 2);
    size_t len = 0;
    for (std::string_view prefix : a.param_prefixes)
      len += prefix.size() + 2;  // "prefix*,"
    params_width = std::max(params_width, len + 1);
  }
  const int nw = static_cast<int>(name_width);
  const int pw = static_cast<int>(params_width);
  std::cout << std::left << std::setw(nw) << "name" << std::setw(9) << "chunk"
            << std::setw(8) << "weight" << std::setw(pw) << "parameters"
            << "description\n";
  for (const simcore::AlgorithmInfo& a : simcore::AlgorithmCatalogue()) {
    std::string params;
    for (std::string_view prefix : a.param_prefixes) {
      if (!params.empty()) params += ",";
      params += std::string(prefix) + "*";
    }
    std::cout << std::setw(nw) << a.name << std::setw(9)
              << (std::string(simcore::ChunkSizeClassName(a.chunk_size_class)) +
                  "/" + std::to_string(jobs::ChunkSizeFor(a.chunk_size_class)))
              << std::setw(8) << simcore::FormatNumber(a.cost_weight(defaults))
              << std::setw(pw) << (params.empty() ? "-" : params)
              << a.description << "\n";
  }
  std::cout << "\nhv.model  description\n";
  for (const simcore::DriverModelInfo& d : simcore::DriverModelCatalogue())
    std::cout << std::setw(10) << d.name << d.description << "\n";
  return kExitOk;
}

}  // namespace platoonlab::cli
