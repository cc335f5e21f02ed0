// The drivers of hv.model = idm, gipps, ovm (docs/model.md section 4, "Other
// driver models"): each HV follows its model's pure function (hv_models.h)
// on what it perceived d_i = ceil(RT_i / dt - 1e-9) steps ago: a ring of
// its lane's gap and speeds per driver (before step 0 the initial steady
// state). RT_i is the platoon's draw (hv.reaction_time_s); the models'
// per-driver parameters (Gipps') come from the iteration's own stream for
// them (StreamPurpose::kDriverModel), drawn for every follower so that
// every algorithm and MPR sees the same drivers. These models have no brake
// lights and no reaction clock: brake_steps() and cue_steps() are -1.
#ifndef SIMCORE_SRC_HV_FOLLOWING_H_
#define SIMCORE_SRC_HV_FOLLOWING_H_

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "driver.h"
#include "hv_models.h"
#include "rng.h"
#include "simcore/params.h"
#include "simcore/platoon.h"

namespace simcore {

class FollowingDriver final : public Driver {
 public:
  explicit FollowingDriver(const Params& params);

  void BeginIteration(const Platoon& platoon) override;
  // Every car's lane as its driver perceives it at step k, into the ring.
  void Sense(int k, const double* x_m, const double* v_mps,
             const double* a_mps2, const double* a_des_prev) override;
  // The model's command on what each HV saw d_i steps ago.
  void Decide(int k, std::span<const int> hvs, double* a_des) override;

  const int* brake_steps() const override { return none_.data(); }
  const int* cue_steps() const override { return none_.data(); }

  // The figures of the last BeginIteration (for tests): d_i, and Gipps'
  // drivers (empty under the other models).
  const std::vector<int>& delay_steps() const { return delay_steps_; }
  const std::vector<hv_models::GippsDriver>& gipps_drivers() const {
    return gipps_;
  }

 private:
  const Params& params_;
  const HvModel model_;
  const Platoon* platoon_ = nullptr;
  std::vector<int> delay_steps_;  // d_i (0 for car 1)
  std::vector<int> none_;         // -1 per car
  // Per car, a ring of its last hist_len_ perceptions (n x hist_len_).
  std::vector<hv_models::Perceived> hist_;
  int hist_len_ = 1;
  std::vector<hv_models::GippsDriver> gipps_;  // per car (hv.model = gipps)
};

// Gipps' driver of one follower from its stream: a_n, s_{n-1}, V_n in that
// order (docs/model.md section 4).
hv_models::GippsDriver DrawGippsDriver(const GippsParams& gipps, Rng& rng);

std::unique_ptr<Driver> MakeFollowingDriver(const Params& params);

}  // namespace simcore

#endif  // SIMCORE_SRC_HV_FOLLOWING_H_
