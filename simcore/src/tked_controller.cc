// TKED placeholder: until the cooperative MPC lands, every ICV falls back to SD
// and every car-step is counted as a fallback (never silent).
#include "tked_controller.h"

#include "per_car_controllers.h"

namespace simcore {
namespace {

class TkedController final : public Controller {
 public:
  explicit TkedController(const Params& params) : params_(params) {}
  void BeginIteration(const StepView&, std::span<const int>) override { counters_ = {}; }
  void Decide(const StepView& view, std::span<const int> icvs, double* a_des) override {
    for (int i : icvs) {
      a_des[i] = SdController::DecideCar(params_.sd, view, i);
      ++counters_.fallbacks;
    }
  }
  SolverCounters counters() const override { return counters_; }

 private:
  const Params& params_;
  SolverCounters counters_;
};

}  // namespace

std::unique_ptr<Controller> MakeTkedController(const Params& params) {
  return std::make_unique<TkedController>(params);
}

}  // namespace simcore
