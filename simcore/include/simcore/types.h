// Algorithms, vehicle types and the records one iteration produces
// (docs/model.md section 7).
#ifndef SIMCORE_TYPES_H_
#define SIMCORE_TYPES_H_

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace simcore {

// The ICVs' collision-avoidance algorithm (the HVs and the lead are the same
// for all).
// The paper's four come first; the baselines of the literature (ACC and the
// CACCs of Plexe and SUMO, docs/model.md section 5) follow.
enum class Algorithm : uint8_t {
  kDB = 0,
  kSD = 1,
  kSMC = 2,
  kTKED = 3,
  kACC = 4,
  kCaccPath = 5,
  kCaccPloeg = 6,
  kMsAcc = 7,
  kMsCacc = 8
};

// Every algorithm, in the order of their values: tables indexed by Algorithm
// are sized std::size(kAlgorithms).
inline constexpr Algorithm kAlgorithms[] = {
    Algorithm::kDB,        Algorithm::kSD,    Algorithm::kSMC,
    Algorithm::kTKED,      Algorithm::kACC,   Algorithm::kCaccPath,
    Algorithm::kCaccPloeg, Algorithm::kMsAcc, Algorithm::kMsCacc};
static_assert(
    [] {
      for (std::size_t i = 0; i < std::size(kAlgorithms); ++i) {
        if (static_cast<std::size_t>(kAlgorithms[i]) != i) return false;
      }
      return true;
    }(),
    "kAlgorithms[i] must have the value i");

const char* AlgorithmName(Algorithm algorithm);  // "DB", "SD", ..., "MS_CACC"
std::optional<Algorithm> ParseAlgorithm(
    std::string_view name);                  // exact, upper case
std::span<const Algorithm> AllAlgorithms();  // kAlgorithms
const char* AlgorithmDescription(Algorithm algorithm);

enum class VehicleType : uint8_t { kLeader = 0, kHV = 1, kICV = 2 };
const char* VehicleTypeName(VehicleType type);  // "leader", "HV", "ICV"
char VehicleTypeLetter(VehicleType type);       // 'L', 'H', 'I'

// The value of a measure that a record does not have: it was stored before
// the measure existed (read back as null).
inline constexpr double kNotRecorded = std::numeric_limits<double>::quiet_NaN();

// A recorded crash (section 6), reported at the striking car i: pair (i-1, i).
struct CrashRecord {
  int car = 0;                    // [-] striking car, 2..n
  double time_s = 0.0;            // [s] t of the step whose update made contact
  double impact_speed_mps = 0.0;  // [m/s] v_i - v_{i-1} before contact
  double energy_loss_j = 0.0;     // [J] eq. (16)
  VehicleType striker_type = VehicleType::kHV;  // car i
  VehicleType struck_type = VehicleType::kHV;   // car i-1
  // The surrogate safety measures of the crash (docs/model.md section 7b);
  // NaN: not recorded (a crash stored before they existed).
  double delta_v_front_mps = kNotRecorded;  // [m/s] car i-1's change of speed
  double delta_v_rear_mps = kNotRecorded;   // [m/s] car i's
  double injury_risk = kNotRecorded;  // [-] the proxy of the larger delta-v
};

inline constexpr double kNoTtc = std::numeric_limits<double>::infinity();

struct IterationRecord {
  uint64_t iteration = 0;  // index within the study, 0-based
  int64_t stream_seed =
      0;  // the iteration's own random stream (from study seed + index)
  std::string layout;          // cars 2..n, 'H' or 'I', e.g. "HIIHHHIHHH"
  int crashes = 0;             // recorded crashes
  double energy_loss_j = 0.0;  // [J] sum over recorded crashes
  double min_gap_m = 0.0;  // [m] smallest bumper gap over all pairs and steps
  double min_ttc_s =
      kNoTtc;     // [s] smallest gap / closing speed; kNoTtc if never closing
  int steps = 0;  // steps simulated
  int contacts = 0;                // every contact, recorded or not
  int solver_solves = 0;           // TKED: optimisations run
  int solver_fallbacks = 0;        // TKED: car-steps that fell back to SD
  int64_t solver_evaluations = 0;  // TKED: cost evaluations over all solves
  // The surrogate safety measures (docs/model.md section 7b) over every
  // follower pair and step; NaN: not recorded (stored before they existed).
  double tet_s = kNotRecorded;             // [s] time exposed to TTC <= TTC*
  double tit_s2 = kNotRecorded;            // [s^2] time-integrated TTC deficit
  double drac_max_mps2 = kNotRecorded;     // [m/s^2] largest DRAC
  double mttc_min_s = kNoTtc;              // [s] smallest MTTC; kNoTtc if none
  std::vector<CrashRecord> crash_records;  // in order of time, then car
};

// One sample of a trajectory (platoonlab trace): one car at one step.
struct TraceSample {
  double t_s;
  int car;  // 1..n
  VehicleType type;
  double x_m, v_mps, a_mps2, a_des_mps2;
  double gap_m;  // to the predecessor; NaN for the lead
  bool crash;    // a contact of this car with its predecessor at this step
};

}  // namespace simcore

#endif  // SIMCORE_TYPES_H_
