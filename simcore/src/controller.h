// The ICV controller interface (internal to simcore). A controller decides the
// desired accelerations of all ICVs of a step at once, so that a cooperative
// planner (TKED) and per-car rules (DB, SD, SMC) plug in the same way. A
// per-car rule is one pure inline function of a lane (lane_view.h) and the
// parameters, run over the step's ICVs by PerLaneController. Adding an
// algorithm: its file pair, its row in the catalogue (catalogue.cc), its docs
// and tests (docs/architecture.md).
#ifndef SIMCORE_SRC_CONTROLLER_H_
#define SIMCORE_SRC_CONTROLLER_H_

#include <memory>
#include <span>
#include <vector>

#include "lane_view.h"
#include "simcore/params.h"
#include "simcore/types.h"
#include "step_view.h"

namespace simcore {

struct SolverCounters {
  int solves = 0;
  int fallbacks = 0;
  long long evaluations = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Called before the first step of every iteration.
  virtual void BeginIteration(const StepView& initial,
                              std::span<const int> icvs) {
    (void)initial;
    (void)icvs;
  }
  // Writes a_des[i] for each ICV index i in `icvs` (0-based car index,
  // ascending). The simulator clamps every a_des to [-D_i, a_max] afterwards.
  virtual void Decide(const StepView& view, std::span<const int> icvs,
                      double* a_des) = 0;
  // Counters since BeginIteration (cooperative solvers only).
  virtual SolverCounters counters() const { return {}; }
};

// A per-car rule's command: a_des of one lane before the clamp. Pure: no
// state beyond its arguments.
using LaneKernel = double (*)(const Params& params, const LaneView& lane);

// Runs kernel `K` over the step's ICVs, one lane at a time (inlined into the
// loop). `params` outlives it.
template <LaneKernel K>
class PerLaneController final : public Controller {
 public:
  explicit PerLaneController(const Params& params) : params_(params) {}
  void Decide(const StepView& view, std::span<const int> icvs,
              double* a_des) override {
    for (int i : icvs) a_des[i] = K(params_, MakeLaneView(view, i));
  }

 private:
  const Params& params_;
};

template <LaneKernel K>
std::unique_ptr<Controller> MakePerLaneController(const Params& params) {
  return std::make_unique<PerLaneController<K>>(params);
}

// A per-car rule with state (an integrator, a control mode): kernel `K` of a
// lane, the parameters and the car's own `State`, which starts as State{} at
// every iteration. Pure but for that state, passed explicitly.
template <typename State>
using StatefulLaneKernel = double (*)(const Params& params,
                                      const LaneView& lane, State* state);

template <typename State, StatefulLaneKernel<State> K>
class StatefulLaneController final : public Controller {
 public:
  explicit StatefulLaneController(const Params& params) : params_(params) {}
  void BeginIteration(const StepView& initial,
                      std::span<const int> icvs) override {
    (void)icvs;
    states_.assign(static_cast<size_t>(initial.n), State{});
  }
  void Decide(const StepView& view, std::span<const int> icvs,
              double* a_des) override {
    for (int i : icvs)
      a_des[i] = K(params_, MakeLaneView(view, i), &states_[i]);
  }

 private:
  const Params& params_;
  std::vector<State> states_;  // per car, index 0 = car 1
};

template <typename State, StatefulLaneKernel<State> K>
std::unique_ptr<Controller> MakeStatefulLaneController(const Params& params) {
  return std::make_unique<StatefulLaneController<State, K>>(params);
}

// The catalogue's controller for `algorithm` (AlgorithmInfoOf(algorithm)
// .make_controller); `params` outlives it.
std::unique_ptr<Controller> MakeController(Algorithm algorithm,
                                           const Params& params);

}  // namespace simcore

#endif  // SIMCORE_SRC_CONTROLLER_H_
