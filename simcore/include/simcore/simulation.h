// Runs one iteration: sense -> decide -> integrate -> collide -> measure, every
// dt, until every car has stopped or t_max (docs/model.md sections 3-7).
#ifndef SIMCORE_SIMULATION_H_
#define SIMCORE_SIMULATION_H_

#include <atomic>
#include <cstdint>
#include <iterator>
#include <memory>
#include <vector>

#include "simcore/params.h"
#include "simcore/platoon.h"
#include "simcore/types.h"

namespace simcore {

class Controller;

// One worker's simulator. Holds the (validated, immutable) parameters and the
// per-iteration buffers, so that no step allocates. Not thread-safe: use one
// per thread; any number may share one Params.
class Simulator {
 public:
  explicit Simulator(const Params& params);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Runs iteration `iteration` of the study seeded `study_seed` for `algorithm`
  // at `mpr`; fills `out` (its vectors are reused). With `trace`, appends one
  // sample per car at t = 0 and after every step.
  void Run(Algorithm algorithm, double mpr, uint64_t study_seed,
           uint64_t iteration, IterationRecord* out,
           std::vector<TraceSample>* trace = nullptr);

  // Runs iterations first, first + 1, ..., first + count - 1 into out[0..count)
  // (each as Run would). Algorithms with a batched kernel in the catalogue
  // (simcore/engine.h) run in the batched engine, kLanes iterations in
  // lockstep on the active instruction-set path; the others, iteration by
  // iteration. The same bits either way.
  void RunBatch(Algorithm algorithm, double mpr, uint64_t study_seed,
                uint64_t first, uint64_t count, IterationRecord* out);

  // The batched engine's buffers (batch_engine.h; internal to simcore).
  struct BatchState;

  // The same on a platoon drawn elsewhere (tests build platoons by hand).
  void RunPlatoon(Algorithm algorithm, const Platoon& platoon, int icv_count,
                  uint64_t iteration, IterationRecord* out,
                  std::vector<TraceSample>* trace = nullptr);

  const Params& params() const { return params_; }

  // A cooperative stop: while `flag` (may be null; owned by the caller, who
  // keeps it alive) is set, Run and RunPlatoon stop before the next step and
  // cancelled() tells so; the record is then partial and must be dropped. The
  // flag is only read (one relaxed load per step), so a run it never stops is
  // bit-identical to a run without one.
  void set_cancel_flag(const std::atomic<bool>* flag) { cancel_ = flag; }
  // True when the last Run/RunPlatoon was stopped by the cancel flag.
  bool cancelled() const { return cancelled_; }

 private:
  Controller* ControllerFor(Algorithm algorithm);

  const Params params_;
  Platoon platoon_;
  // One controller per algorithm, indexed by Algorithm, made on first use.
  std::unique_ptr<Controller> controllers_[std::size(kAlgorithms)];
  struct StepPipeline;  // one iteration's state and the stages of a step
  std::unique_ptr<StepPipeline> pipeline_;
  std::unique_ptr<BatchState> batch_;
  const std::atomic<bool>* cancel_ = nullptr;
  bool cancelled_ = false;
};

// Convenience: one iteration with a fresh simulator.
IterationRecord RunIteration(const Params& params, Algorithm algorithm,
                             double mpr, uint64_t study_seed,
                             uint64_t iteration);

}  // namespace simcore

#endif  // SIMCORE_SIMULATION_H_
