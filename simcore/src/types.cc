#include "simcore/types.h"

namespace simcore {

const char* AlgorithmName(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kDB:
      return "DB";
    case Algorithm::kSD:
      return "SD";
    case Algorithm::kSMC:
      return "SMC";
    case Algorithm::kTKED:
      return "TKED";
  }
  return "?";
}

const char* AlgorithmDescription(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kDB:
      return "Direct braking, eq. (2): full braking from the lead's V2V brake "
             "event";
    case Algorithm::kSD:
      return "Safe distance, eqs. (3)-(4): least deceleration that matches the "
             "predecessor's speed before the gap shrinks to T_thw*v + eps";
    case Algorithm::kSMC:
      return "Sliding-mode CACC (PATH), eqs. (5)-(7): predecessor and lead "
             "accelerations with spacing-error feedback";
    case Algorithm::kTKED:
      return "Cooperative MPC, eqs. (8)-(11): one planner minimises the summed "
             "relative kinetic energy density of every pair next to an ICV";
  }
  return "";
}

std::optional<Algorithm> ParseAlgorithm(std::string_view name) {
  for (Algorithm a : kAlgorithms) {
    if (name == AlgorithmName(a)) return a;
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
