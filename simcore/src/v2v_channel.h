// V2V: the messages the cars broadcast and the one channel that carries them
// (internal to simcore; docs/model.md section 5). Every car sends its state at
// the start of every step; what a receiver has at step k is, per sender, the
// newest message delivered by then. The first (and today only) model of the
// channel is a fixed delay of icv.comm_delay_steps steps, lossless; latency
// distributions and losses belong here, behind the same Received().
#ifndef SIMCORE_SRC_V2V_CHANNEL_H_
#define SIMCORE_SRC_V2V_CHANNEL_H_

#include <cstddef>
#include <vector>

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

// The fixed-delay channel of one simulator: a ring of the last delay + 1
// steps' messages, step-major, so that a step's sending and receiving are
// contiguous. Begin sizes it once per iteration; Send allocates nothing.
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
  }

  // The start of step k: every car sends (v, a) of step k and its command u
  // in force (the previous step's a_des); then received() holds, per car, its
  // state of step k - delay (the initial state while k < delay).
  void Send(int k, const double* v_mps, const double* a_mps2,
            const double* u_mps2) {
    V2vMessage* const out =
        ring_msgs_.data() + static_cast<size_t>(k % ring_) * n_;
    for (int i = 0; i < n_; ++i)
      out[i] = V2vMessage{v_mps[i], a_mps2[i], k, u_mps2[i]};
    if (k >= delay_) {
      received_ =
          ring_msgs_.data() + static_cast<size_t>((k - delay_) % ring_) * n_;
    }
  }

  // Per car (index 0 = the lead): the message the others hold of it; valid
  // until the next Send.
  const V2vMessage* received() const { return received_; }
  int delay_steps() const { return delay_; }

 private:
  int n_ = 0;
  int delay_ = 0;
  int ring_ = 1;
  std::vector<V2vMessage> ring_msgs_;  // ring_ x n, step-major
  std::vector<V2vMessage> initial_;    // what stands in before the first
  const V2vMessage* received_ = nullptr;
};

}  // namespace simcore

#endif  // SIMCORE_SRC_V2V_CHANNEL_H_
