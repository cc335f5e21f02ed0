#include "controller.h"
#include "per_car_controllers.h"
#include "tked_controller.h"

namespace simcore {

std::unique_ptr<Controller> MakeController(Algorithm algorithm,
                                           const Params& params) {
  switch (algorithm) {
    case Algorithm::kDB:
      return std::make_unique<DbController>();
    case Algorithm::kSD:
      return std::make_unique<SdController>(params.sd);
    case Algorithm::kSMC:
      return std::make_unique<SmcController>(params.smc);
    case Algorithm::kTKED:
      return MakeTkedController(params);
  }
  return nullptr;
}

}  // namespace simcore
