// The batched engine's buffers of one simulator (internal to simcore; the
// engine itself: batch_engine.cc and batch_kernel.h).
#ifndef SIMCORE_SRC_BATCH_ENGINE_H_
#define SIMCORE_SRC_BATCH_ENGINE_H_

#include <cstdint>
#include <vector>

#include "batch_job.h"
#include "simcore/platoon.h"
#include "simcore/simulation.h"

namespace simcore {

// Sized on each RunBatch for the platoon size; steps allocate nothing.
struct Simulator::BatchState {
  Platoon platoons[batch::kLanes];         // each lane's iteration's platoon
  uint64_t lane_slot[batch::kLanes] = {};  // its index within the call
  std::vector<double> soa;  // every per-car-and-lane double array, end to end
  std::vector<unsigned char> flags;  // contacted, hit
  std::vector<VehicleType> types;    // [lane][car]
  std::vector<CrashRecord> crashes;
  batch::Job job;
};

}  // namespace simcore

#endif  // SIMCORE_SRC_BATCH_ENGINE_H_
