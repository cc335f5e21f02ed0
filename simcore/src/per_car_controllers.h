// DB, SD and SMC: rules that decide each ICV on its own.
#ifndef SIMCORE_SRC_PER_CAR_CONTROLLERS_H_
#define SIMCORE_SRC_PER_CAR_CONTROLLERS_H_

#include "controller.h"

namespace simcore {

class DbController final : public Controller {
 public:
  void Decide(const StepView& view, std::span<const int> icvs,
              double* a_des) override;
};

class SdController final : public Controller {
 public:
  explicit SdController(const SdParams& sd) : sd_(sd) {}
  void Decide(const StepView& view, std::span<const int> icvs,
              double* a_des) override;
  // SD's a_des for car index i (also TKED's fallback).
  static double DecideCar(const SdParams& sd, const StepView& view, int i);

 private:
  const SdParams sd_;
};

class SmcController final : public Controller {
 public:
  explicit SmcController(const SmcParams& smc) : smc_(smc) {}
  void Decide(const StepView& view, std::span<const int> icvs,
              double* a_des) override;

 private:
  const SmcParams smc_;
};

}  // namespace simcore

#endif  // SIMCORE_SRC_PER_CAR_CONTROLLERS_H_
