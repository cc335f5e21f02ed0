// V2V: the messages the cars broadcast and the one channel that carries them
// (internal to simcore; docs/model.md section 5). Every car sends its state at
// the start of every step; what a receiver has at step k is, per sender, the
// newest message delivered by then. The paper's channel is a fixed delay of
// icv.comm_delay_steps steps, lossless (the fast path below); v2v.latency and
// v2v.loss (docs/model.md section 11.3) give each message its own latency and
// a chance to be lost, drawn from the iteration's V2V stream. A receiver
// holds the newest message it got (a lost or overtaken one changes nothing):
// every controller sees the last value it received, and fresh(i) / age tell a
// controller with a fallback whether car i's message of this step arrived.
#ifndef SIMCORE_SRC_V2V_CHANNEL_H_
#define SIMCORE_SRC_V2V_CHANNEL_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rng.h"
#include "simcore/params.h"

namespace simcore {

// A car's broadcast state as received.
struct V2vMessage {
  double v_mps = 0.0;   // its speed at the step it was sent
  double a_mps2 = 0.0;  // its actual acceleration then
  int sent_step = -1;   // that step; -1: nothing received yet (the initial
                        // state stands in: v0, a = 0)
  // Its commanded acceleration then: the a_des (after the clamp) it was
  // executing, decided at the step before (0 before step 0). Ploeg's CACC
  // feeds it forward.
  double u_mps2 = 0.0;
};

// The channel of one simulator. Fixed and lossless: a ring of the last
// delay + 1 steps' messages, step-major, so that a step's sending and
// receiving are contiguous. Otherwise: a ring by arrival step of the newest
// message of each car arriving then, and the held messages. Begin sizes it
// once per iteration; Send allocates nothing.
class V2vChannel {
 public:
  // Before step 0: n cars at v0, a = 0; messages arrive delay_steps late.
  void Begin(int n, int delay_steps, double v0_mps) {
    n_ = n;
    delay_ = delay_steps;
    ring_ = delay_steps + 1;
    ring_msgs_.assign(static_cast<size_t>(n) * ring_, V2vMessage{});
    initial_.assign(n, V2vMessage{v0_mps, 0.0, -1, 0.0});
    received_ = initial_.data();
    random_ = false;
    fresh_.assign(n, 0);
    lost_ = 0;
  }

  // The same with the quality of `v2v` (fixed latency = delay_steps): draws
  // from the iteration's own V2V stream only when v2v is not the paper's.
  void Begin(int n, int delay_steps, double v0_mps, const V2vParams& v2v,
             int64_t stream_seed) {
    Begin(n, delay_steps, v0_mps);
    if (v2v.latency == V2vLatency::kFixed && v2v.loss == V2vLoss::kNone) return;
    random_ = true;
    q_ = &v2v;
    rng_ = Rng(IterationStreams::OwnSeed(
        static_cast<uint64_t>(stream_seed),
        static_cast<uint8_t>(StreamPurpose::kV2vLoss)));
    max_latency_ = delay_steps;
    if (v2v.latency == V2vLatency::kUniform ||
        v2v.latency == V2vLatency::kNormal) {
      max_latency_ = v2v.latency_max_steps;
    } else if (v2v.latency == V2vLatency::kTable) {
      max_latency_ = static_cast<int>(v2v.latency_table.size()) - 1;
      cdf_.assign(v2v.latency_table.size(), 0.0);
      double sum = 0.0;
      for (double w : v2v.latency_table) sum += w;
      double acc = 0.0;
      for (size_t d = 0; d < cdf_.size(); ++d) {
        acc += v2v.latency_table[d];
        cdf_[d] = acc / sum;
      }
    }
    ring_ = max_latency_ + 1;
    ring_msgs_.assign(static_cast<size_t>(n) * ring_, V2vMessage{});
    held_ = initial_;
    received_ = held_.data();
    bad_.assign(n, 0);
  }

  // The start of step k: every car sends (v, a) of step k and its command u
  // in force (the previous step's a_des); then received() holds, per car, its
  // state of step k - delay (the initial state while k < delay).
  void Send(int k, const double* v_mps, const double* a_mps2,
            const double* u_mps2) {
    if (random_) return SendRandom(k, v_mps, a_mps2, u_mps2);
    V2vMessage* const out =
        ring_msgs_.data() + static_cast<size_t>(k % ring_) * n_;
    for (int i = 0; i < n_; ++i)
      out[i] = V2vMessage{v_mps[i], a_mps2[i], k, u_mps2[i]};
    if (k >= delay_) {
      received_ =
          ring_msgs_.data() + static_cast<size_t>((k - delay_) % ring_) * n_;
      if (k == delay_) std::fill(fresh_.begin(), fresh_.end(), 1);
    }
  }

  // Per car (index 0 = the lead): the message the others hold of it; valid
  // until the next Send.
  const V2vMessage* received() const { return received_; }
  // Per car: 1 when a message of it arrived at this step (its held message
  // is of this step's delivery), 0 when the last one was lost, is late or
  // none came yet. The held message's age at step k is k - sent_step.
  const char* fresh() const { return fresh_.data(); }
  int delay_steps() const { return delay_; }
  // Messages lost so far this iteration (the channel's own count).
  int64_t lost() const { return lost_; }

 private:
  // A message's latency [steps], drawn.
  int Latency() {
    switch (q_->latency) {
      case V2vLatency::kFixed:
        return delay_;
      case V2vLatency::kUniform:
        return q_->latency_min_steps +
               static_cast<int>(rng_.Below(static_cast<uint32_t>(
                   q_->latency_max_steps - q_->latency_min_steps + 1)));
      case V2vLatency::kNormal: {
        const double d = std::nearbyint(
            rng_.Normal(q_->latency_mean_steps, q_->latency_sd_steps));
        return static_cast<int>(
            std::clamp(d, static_cast<double>(q_->latency_min_steps),
                       static_cast<double>(q_->latency_max_steps)));
      }
      case V2vLatency::kTable: {
        const double u = rng_.Uniform01();
        for (size_t d = 0; d + 1 < cdf_.size(); ++d)
          if (u < cdf_[d]) return static_cast<int>(d);
        return static_cast<int>(cdf_.size()) - 1;
      }
    }
    return delay_;
  }

  // Per car, in car order: (Gilbert-Elliott: the state's transition, then)
  // the loss draw, then the latency of a message not lost; then the arrivals
  // of step k replace the held messages they are newer than.
  void SendRandom(int k, const double* v_mps, const double* a_mps2,
                  const double* u_mps2) {
    for (int i = 0; i < n_; ++i) {
      bool lost;
      if (q_->loss == V2vLoss::kGilbertElliott) {
        const double flip = rng_.Uniform01();
        if (bad_[i]) {
          if (flip < q_->ge_p_bad_good) bad_[i] = 0;
        } else if (flip < q_->ge_p_good_bad) {
          bad_[i] = 1;
        }
        lost =
            rng_.Uniform01() < (bad_[i] ? q_->ge_loss_bad : q_->ge_loss_good);
      } else {
        lost = q_->loss == V2vLoss::kBernoulli && rng_.Uniform01() < q_->loss_p;
      }
      if (lost) {
        ++lost_;
        continue;
      }
      const int d = Latency();
      V2vMessage& slot =
          ring_msgs_[static_cast<size_t>((k + d) % ring_) * n_ + i];
      slot = V2vMessage{v_mps[i], a_mps2[i], k, u_mps2[i]};  // the newest sent
    }
    V2vMessage* const arriving =
        ring_msgs_.data() + static_cast<size_t>(k % ring_) * n_;
    for (int i = 0; i < n_; ++i) {
      fresh_[i] = 0;
      if (arriving[i].sent_step > held_[i].sent_step) {
        held_[i] = arriving[i];
        fresh_[i] = 1;
      }
      arriving[i].sent_step = -1;
    }
  }

  int n_ = 0;
  int delay_ = 0;
  int ring_ = 1;
  std::vector<V2vMessage> ring_msgs_;  // ring_ x n, step-major
  std::vector<V2vMessage> initial_;    // what stands in before the first
  const V2vMessage* received_ = nullptr;
  std::vector<char> fresh_;
  // The drawn channel (random_): its parameters, stream, latency CDF (table),
  // held messages and Gilbert-Elliott state per sender.
  bool random_ = false;
  const V2vParams* q_ = nullptr;
  Rng rng_{0};
  int max_latency_ = 0;
  std::vector<double> cdf_;
  std::vector<V2vMessage> held_;
  std::vector<char> bad_;
  int64_t lost_ = 0;
};

}  // namespace simcore

#endif  // SIMCORE_SRC_V2V_CHANNEL_H_
