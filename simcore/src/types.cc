#include "simcore/types.h"

#include "simcore/catalogue.h"

namespace simcore {

// Names and descriptions are the catalogue's (simcore/src/catalogue.cc).
const char* AlgorithmName(Algorithm algorithm) {
  return AlgorithmInfoOf(algorithm).name;
}

const char* AlgorithmDescription(Algorithm algorithm) {
  return AlgorithmInfoOf(algorithm).description;
}

std::optional<Algorithm> ParseAlgorithm(std::string_view name) {
  for (const AlgorithmInfo& a : AlgorithmCatalogue()) {
    if (name == a.name) return a.algorithm;
  }
  return std::nullopt;
}

std::span<const Algorithm> AllAlgorithms() { return kAlgorithms; }

const char* VehicleTypeName(VehicleType type) {
  switch (type) {
    case VehicleType::kLeader:
      return "leader";
    case VehicleType::kHV:
      return "HV";
    case VehicleType::kICV:
      return "ICV";
  }
  return "?";
}

char VehicleTypeLetter(VehicleType type) {
  switch (type) {
    case VehicleType::kLeader:
      return 'L';
    case VehicleType::kHV:
      return 'H';
    case VehicleType::kICV:
      return 'I';
  }
  return '?';
}

}  // namespace simcore
