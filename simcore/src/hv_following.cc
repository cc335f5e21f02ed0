#include "hv_following.h"

#include <algorithm>
#include <cstddef>

#include "hv_paper.h"

namespace simcore {
namespace {

double DrawClamped(Rng& rng, const ClampedNormal& d) {
  return std::min(std::max(rng.Normal(d.mean, d.sd), d.min), d.max);
}

}  // namespace

hv_models::GippsDriver DrawGippsDriver(const GippsParams& gipps, Rng& rng) {
  hv_models::GippsDriver d;
  d.accel_mps2 = DrawClamped(rng, gipps.max_accel_mps2);
  d.brake_mps2 = -gipps.decel_to_accel * d.accel_mps2;
  d.size_m = DrawClamped(rng, gipps.effective_size_m);
  d.desired_mps = DrawClamped(rng, gipps.desired_speed_kmh) / 3.6;
  d.leader_brake_mps2 = hv_models::GippsLeaderEstimate(d.brake_mps2);
  d.tau_s = gipps.tau_s;
  return d;
}

FollowingDriver::FollowingDriver(const Params& params)
    : params_(params), model_(params.hv.model) {}

void FollowingDriver::BeginIteration(const Platoon& platoon) {
  platoon_ = &platoon;
  const int n = platoon.n;
  delay_steps_.assign(n, 0);
  int max_delay = 0;
  for (int i = 1; i < n; ++i) {
    delay_steps_[i] =
        hv_paper::ReactionSteps(platoon.reaction_time_s[i], params_.time.dt_s);
    max_delay = std::max(max_delay, delay_steps_[i]);
  }
  none_.assign(n, -1);
  hist_len_ = max_delay + 1;
  hist_.resize(static_cast<size_t>(n) * hist_len_);
  for (int i = 0; i < n; ++i) {
    const hv_models::Perceived initial{platoon.gap_m[i], platoon.v0_mps,
                                       platoon.v0_mps};
    std::fill_n(hist_.begin() + static_cast<size_t>(i) * hist_len_, hist_len_,
                initial);
  }
  gipps_.clear();
  if (model_ == HvModel::kGipps) {
    // The stream of this purpose, for every follower (common random
    // numbers): it shifts no other draw.
    Rng rng(IterationStreams::OwnSeed(
        static_cast<uint64_t>(platoon.stream_seed),
        static_cast<uint8_t>(StreamPurpose::kDriverModel)));
    gipps_.resize(n);
    for (int i = 1; i < n; ++i)
      gipps_[i] = DrawGippsDriver(params_.hv.gipps, rng);
  }
}

void FollowingDriver::Sense(int k, const double* x_m, const double* v_mps,
                            const double*, const double*) {
  const int n = platoon_->n;
  const int slot = k % hist_len_;
  const double* const length = platoon_->length_m.data();
  hv_models::Perceived* const hist = hist_.data();
  for (int i = 1; i < n; ++i) {
    hist[static_cast<size_t>(i) * hist_len_ + slot] = {
        BumperGap(x_m[i - 1], x_m[i], length[i - 1]), v_mps[i], v_mps[i - 1]};
  }
}

void FollowingDriver::Decide(int k, std::span<const int> hvs, double* a_des) {
  const Platoon& p = *platoon_;
  const hv_models::Perceived* const hist = hist_.data();
  const double* const length = p.length_m.data();
  for (int i : hvs) {
    // What driver i saw d_i steps ago (the initial state before step 0).
    const int back = std::max(0, k - delay_steps_[i]);
    const hv_models::Perceived& seen =
        hist[static_cast<size_t>(i) * hist_len_ + back % hist_len_];
    double a = 0.0;
    switch (model_) {
      case HvModel::kIdm:
        a = hv_models::IdmAccel(params_.hv.idm, seen);
        break;
      case HvModel::kGipps:
        a = hv_models::GippsAccel(gipps_[i], seen, length[i - 1]);
        break;
      case HvModel::kOvm:
        a = hv_models::OvmAccel(params_.hv.ovm, seen.gap_m + length[i - 1],
                                seen.v_mps);
        break;
      case HvModel::kPaper:
        break;
    }
    a_des[i] = a;
  }
}

std::unique_ptr<Driver> MakeFollowingDriver(const Params& params) {
  return std::make_unique<FollowingDriver>(params);
}

}  // namespace simcore
