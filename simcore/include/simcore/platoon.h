// What one iteration draws (docs/model.md section 2), from the iteration's own
// stream. Independent of the algorithm and the MPR: common random numbers.
#ifndef SIMCORE_PLATOON_H_
#define SIMCORE_PLATOON_H_

#include <cstdint>
#include <vector>

#include "simcore/params.h"
#include "simcore/types.h"

namespace simcore {

// The stream of iteration `iteration` of a study seeded `study_seed` (section
// 8): a function of those two numbers only. Non-negative (fits SQLite's
// INTEGER).
int64_t IterationStreamSeed(uint64_t study_seed, uint64_t iteration);

// Number of ICVs among the followers: round(mpr * (n - 1)).
int IcvCount(int n_vehicles, double mpr);

// A vehicle's class in a mixed fleet (docs/model.md section 11.2).
enum class VehicleClass : uint8_t { kCar = 0, kTruck = 1, kBus = 2 };

struct Platoon {
  int64_t stream_seed = 0;
  int n = 0;
  double v0_mps = 0.0;  // [m/s] initial speed of every car
  // Per car, index 0 = car 1 (the lead). Followers' entries only where noted.
  std::vector<double> mass_kg;
  std::vector<double> length_m;
  std::vector<double> max_decel_mps2;  // D_i > 0
  std::vector<double>
      gap_m;  // initial bumper gap to the predecessor (0 for car 1)
  std::vector<double> x0_m;               // initial positions, x_1 = 0
  std::vector<double> reaction_time_s;    // HV RT_i (0 for car 1)
  std::vector<double> sensitivity_per_s;  // HV alpha_i (0 for car 1)
  std::vector<int>
      icv_order;  // car numbers 2..n in ICV order; the first k are ICVs
  // Scenarios (section 11): each car's class (all cars unless fleet.*_share
  // > 0), and how icv_order is read: spread and clustered choose the first k
  // by the count itself (clustered at cluster_u in [0, 1)).
  std::vector<VehicleClass> vehicle_class;
  IcvPlacement placement = IcvPlacement::kRandom;
  double cluster_u = 0.0;

  // Types of cars 1..n when `icv_count` followers are ICVs (index 0 = car 1).
  std::vector<VehicleType> Types(int icv_count) const;
};

// Draws the platoon of one iteration (params must be valid).
Platoon DrawPlatoon(const Params& params, uint64_t study_seed,
                    uint64_t iteration);

// 'H'/'I' for cars 2..n, e.g. "HIIHHHIHHH".
std::string LayoutString(const std::vector<VehicleType>& types);

}  // namespace simcore

#endif  // SIMCORE_PLATOON_H_
