// The batched step engine's kernel (docs/model.md section 12), included by
// batch_sse2.cc, batch_avx2.cc and batch_avx512.cc, each compiled for its
// instruction set with -ffp-contract=off (no fused multiply-adds) and no
// fast-math, so that every path computes the same IEEE operations as the
// scalar reference (simulation.cc, models.h, hv_paper.h, ssm.h, the
// controllers) in the same order: the same bits. Everything here is in an
// anonymous namespace and calls no shared inline function (batch_job.h says
// why); min, max and clamp are written as the standard library defines them.
//
// The stages are loops over lanes (the inner loop, kLanes wide), which the
// compiler vectorizes: branches are selects, both sides computed, and
// conditions combine with & and | (no short circuit). A division or square
// root that only a rare lane needs runs only when some lane of the car's row
// needs it. Each lane runs its own iteration at its own step; the V2V ring
// and the delayed reading's speed ring are indexed by the job's step, which
// all lanes share. When a lane's iteration ends, lane_done refills it.

#ifndef SIMCORE_SRC_BATCH_KERNEL_H_
#define SIMCORE_SRC_BATCH_KERNEL_H_

#ifndef SIMCORE_BATCH_SUFFIX
#error "define SIMCORE_BATCH_SUFFIX before including batch_kernel.h"
#endif

#include "batch_job.h"

namespace simcore::batch {
namespace {

constexpr int L = kLanes;
// ssm.h's kSsmSlack and kNoMttc.
constexpr double kSlack = 1e-9;
constexpr double kInf = __builtin_inf();

// c ? a : b with both sides used, as a bitwise blend: the compiler may not
// move a floating-point operation into a branch (it could trap), which would
// keep the loop scalar; a blend leaves nothing to move. The same bits.
inline double Sel(bool c, double a, double b) {
#ifdef SIMCORE_BATCH_SELECT_TERNARY
  // (SSE2: GCC 12 vectorizes more of the loops with a plain select.)
  return c ? a : b;
#else
  uint64_t ua, ub;
  __builtin_memcpy(&ua, &a, sizeof ua);
  __builtin_memcpy(&ub, &b, sizeof ub);
  const uint64_t m = 0 - static_cast<uint64_t>(c);
  const uint64_t r = (ua & m) | (ub & ~m);
  double out;
  __builtin_memcpy(&out, &r, sizeof out);
  return out;
#endif
}

// A condition as an all-ones / zero word: an OR over the lanes of these
// vectorizes, an OR of bools does not (GCC 12).
inline uint64_t Mask(bool c) { return 0 - static_cast<uint64_t>(c); }

// std::min / std::max / std::clamp, exactly.
inline double Min(double a, double b) { return Sel(b < a, b, a); }
inline double Max(double a, double b) { return Sel(a < b, b, a); }
inline double Clamp(double x, double lo, double hi) {
  return Sel(x < lo, lo, Sel(hi < x, hi, x));
}

struct DbRule {
  static constexpr bool kDivides = false;
  // Eq. (2): full braking from the step the lead's brake event arrives.
  static double Command(const Constants& /*k*/, bool lead_brake_received,
                        double /*gap*/, double v, double /*vp*/, double /*ap*/,
                        double d, double /*gap0*/, double /*vl*/,
                        double /*al*/) {
    return Sel(lead_brake_received & (v > 0.0), -d, 0.0);
  }
  static bool Needs(const Constants&, double, double, double) { return false; }
};

struct SdRule {
  static constexpr bool kDivides = true;
  // Eqs. (3)-(4) (models.h SdDesiredAccel), branch-free; `r` only where a
  // lane of the row reaches it (Needs).
  static bool Needs(const Constants& k, double gap, double v, double vp) {
    const double s_safe = k.sd_time_headway_s * v + k.sd_eps_m;
    return !(vp >= v) & !(gap <= s_safe);
  }
  template <bool kDiv>
  static double CommandT(const Constants& k, double gap, double v, double vp,
                         double d) {
    const double s_safe = k.sd_time_headway_s * v + k.sd_eps_m;
    const double r = kDiv ? (vp * vp - v * v) / (2.0 * (gap - s_safe)) : 0.0;
    return Sel(vp >= v, 0.0, Sel(gap <= s_safe, -d, r));
  }
};

struct SmcRule {
  static constexpr bool kDivides = false;
  // Eq. (7) (models.h SmcDesiredAccel, smc_controller.h's inputs).
  static double Command(const Constants& k, bool /*lead_brake_received*/,
                        double gap, double v, double vp, double ap,
                        double /*d*/, double gap0, double vl, double al) {
    const double q = k.smc_q;
    const double w = k.smc_omega_n_radps;
    const double c = k.smc_c;
    const double e = gap0 - gap;
    const double de = v - vp;
    return (1.0 - c) * ap + c * al - (2.0 * k.smc_xi - c * q) * w * de -
           q * w * c * (v - vl) - w * w * e;
  }
  static bool Needs(const Constants&, double, double, double) { return false; }
};

template <typename Rule>
void RunKernel(Job* job) {
  const Constants kc = job->k;  // a local copy: invariant in every loop
  const int n = job->n;
  double* __restrict x = job->x;
  double* __restrict v = job->v;
  double* __restrict a = job->a;
  double* __restrict a_des = job->a_des;
  double* __restrict v_prev = job->v_prev;
  double* __restrict brake_step = job->brake_step;
  double* __restrict cue_step = job->cue_step;
  const double* __restrict len = job->length_m;
  const double* __restrict dmax = job->max_decel_mps2;
  const double* __restrict alpha = job->alpha_per_s;
  const double* __restrict rsteps = job->reaction_steps;
  const double* __restrict is_icv = job->is_icv;
  const double* __restrict gap0 = job->gap0_m;
  const double* __restrict v0 = job->v0_mps;
  const double* __restrict kloc = job->step;
  double* __restrict gap_min = job->min_gap_m;
  double* __restrict ttc_min = job->min_ttc_s;
  double* __restrict tet = job->tet_s;
  double* __restrict tit = job->tit_s2;
  double* __restrict drac = job->drac_max_mps2;
  double* __restrict mttc = job->mttc_min_s;
  const int ring = kc.ring;
  const int hist = kc.hist_len;
  const double dt = kc.dt_s;
  const double thr = kc.ttc_threshold_s;
  const double comm_delay = static_cast<double>(kc.comm_delay_steps);

  int ring_slot = 0;  // K % ring
  int hist_slot = 0;  // K % hist
  for (long long K = 0;; ++K) {
    int remaining = 0;
    for (int l = 0; l < L; ++l) remaining += job->active[l];
    if (remaining == 0) break;
    if (job->cancel_requested && job->cancel_requested(job->cancel_arg)) {
      job->cancelled = true;
      return;
    }

    // ---- Sense: the HVs' lights and cues (or the delayed speeds), V2V.
    if (kc.hv_delayed) {
      for (int i = 0; i < n; ++i) {
        for (int l = 0; l < L; ++l)
          job->v_hist[(i * hist + hist_slot) * L + l] = v[i * L + l];
      }
    } else {
      for (int i = 0; i < n; ++i) {
        for (int l = 0; l < L; ++l) {
          const int j = i * L + l;
          const bool on =
              kc.commanded_lights ? a_des[j] < 0.0 : a[j] < kc.brake_light_mps2;
          brake_step[j] =
              Sel((brake_step[j] < 0.0) & on, kloc[l], brake_step[j]);
        }
      }
      if (kc.looming_radps > 0.0) {
        for (int i = 1; i < n; ++i) {
          for (int l = 0; l < L; ++l) {
            const int j = i * L + l, p = j - L;
            const double gap = x[p] - x[j] - len[p];
            const double closing = v[j] - v[p];
            const bool looming =
                (closing > 0.0) &
                ((gap <= 0.0) | (1.8 * closing > kc.looming_radps * gap * gap));
            const double cue = Sel(brake_step[p] >= 0.0, brake_step[p],
                                   Sel(looming, kloc[l], -1.0));
            cue_step[j] = Sel(cue_step[j] >= 0.0, cue_step[j], cue);
          }
        }
      } else {
        // No looming cue: the clock starts at the predecessor's lights.
        for (int i = 1; i < n; ++i) {
          for (int l = 0; l < L; ++l) {
            const int j = i * L + l, p = j - L;
            const double cue = Sel(brake_step[p] >= 0.0, brake_step[p], -1.0);
            cue_step[j] = Sel(cue_step[j] >= 0.0, cue_step[j], cue);
          }
        }
      }
    }
    double lead_v_msg[L], lead_a_msg[L];
    uint64_t received[L];  // a word, not a bool (the loops below vectorize)
    {
      for (int l = 0; l < L; ++l) {
        job->lead_v_ring[ring_slot * L + l] = v[l];
        job->lead_a_ring[ring_slot * L + l] = a[l];
      }
      int from = ring_slot - kc.comm_delay_steps;
      if (from < 0) from += ring;
      for (int l = 0; l < L; ++l) {
        received[l] = Mask(kloc[l] >= comm_delay);
        lead_v_msg[l] =
            Sel(received[l] != 0, job->lead_v_ring[from * L + l], v0[l]);
        lead_a_msg[l] =
            Sel(received[l] != 0, job->lead_a_ring[from * L + l], 0.0);
      }
    }

    // ---- Decide: the lead, HVs and ICVs by mask, then the clamp. The ICVs
    // see the state of step k (a_des is overwritten in place, front to back,
    // and read only for its own car).
    for (int l = 0; l < L; ++l) {
      a_des[l] = Clamp(Sel(v[l] > 0.0, -dmax[l], 0.0), -dmax[l], kc.a_max_mps2);
    }
    for (int i = 1; i < n; ++i) {
      if (kc.hv_delayed) {
        for (int l = 0; l < L; ++l) {
          const int j = i * L + l;
          const double back = kloc[l] - rsteps[j];
          int s = hist_slot - static_cast<int>(rsteps[j]);
          s += s < 0 ? hist : 0;
          const double vp =
              back < 0.0 ? v0[l] : job->v_hist[((i - 1) * hist + s) * L + l];
          const double vv =
              back < 0.0 ? v0[l] : job->v_hist[(i * hist + s) * L + l];
          a_des[j] = alpha[j] * (vp - vv);
        }
      } else {
        for (int l = 0; l < L; ++l) {
          const int j = i * L + l, p = j - L;
          const bool reacting =
              (cue_step[j] >= 0.0) & (kloc[l] >= cue_step[j] + rsteps[j]);
          const double hv = alpha[j] * (v_prev[p] - v_prev[j]);
          a_des[j] = Sel(reacting, hv, 0.0);
        }
      }
      if constexpr (Rule::kDivides) {
        uint64_t any = 0;
        for (int l = 0; l < L; ++l) {
          const int j = i * L + l, p = j - L;
          const double gap = x[p] - x[j] - len[p];
          any |= Mask((is_icv[j] != 0.0) & Rule::Needs(kc, gap, v[j], v[p]));
        }
        if (any) {
          for (int l = 0; l < L; ++l) {
            const int j = i * L + l, p = j - L;
            const double gap = x[p] - x[j] - len[p];
            const double icv =
                Rule::template CommandT<true>(kc, gap, v[j], v[p], dmax[j]);
            const double cmd = Sel(is_icv[j] != 0.0, icv, a_des[j]);
            a_des[j] = Clamp(cmd, -dmax[j], kc.a_max_mps2);
          }
        } else {
          for (int l = 0; l < L; ++l) {
            const int j = i * L + l, p = j - L;
            const double gap = x[p] - x[j] - len[p];
            const double icv =
                Rule::template CommandT<false>(kc, gap, v[j], v[p], dmax[j]);
            const double cmd = Sel(is_icv[j] != 0.0, icv, a_des[j]);
            a_des[j] = Clamp(cmd, -dmax[j], kc.a_max_mps2);
          }
        }
      } else {
        for (int l = 0; l < L; ++l) {
          const int j = i * L + l, p = j - L;
          const double gap = x[p] - x[j] - len[p];
          const double icv =
              Rule::Command(kc, received[l] != 0, gap, v[j], v[p], a[p],
                            dmax[j], gap0[j], lead_v_msg[l], lead_a_msg[l]);
          const double cmd = Sel(is_icv[j] != 0.0, icv, a_des[j]);
          a_des[j] = Clamp(cmd, -dmax[j], kc.a_max_mps2);
        }
      }
    }

    // ---- Integrate: eq. (13) with the stop rule (models.h Integrate).
    for (int j = 0; j < n * L; ++j) {
      const double v_old = v[j], a_old = a[j];
      v_prev[j] = v_old;
      x[j] += v_old * dt;
      double vn = v_old + a_old * dt;
      vn = Sel(vn < 0.0, 0.0, vn);
      double an = kc.c_old * a_old + kc.c_des * a_des[j];
      an = Sel((vn == 0.0) & (an < 0.0), 0.0, an);
      v[j] = vn;
      a[j] = an;
    }

    // ---- Collide: eqs. (14)-(16), front to back; the contact test is
    // vectorized, a contact handled lane by lane.
    for (int i = 1; i < n; ++i) {
      uint64_t any = 0;
      for (int l = 0; l < L; ++l) {
        const int j = i * L + l, p = j - L;
        const double gap = x[p] - x[j] - len[p];
        any |= Mask((gap < kc.contact_gap_m) & (v[j] > v[p]));
      }
      if (!any) continue;
      for (int l = 0; l < L; ++l) {
        const int j = i * L + l, p = j - L;
        const double gap = x[p] - x[j] - len[p];
        if (!(gap < kc.contact_gap_m && v[j] > v[p])) continue;
        const double mp = job->mass_kg[p], mf = job->mass_kg[j];
        const double cr = kc.restitution;
        const double vp0 = v[p], vf0 = v[j];
        const double impact = vf0 - vp0;
        const double sum = mp + mf;
        const double vp1 = ((mp - cr * mf) * vp0 + (1.0 + cr) * mf * vf0) / sum;
        const double vf1 = ((mf - cr * mp) * vf0 + (1.0 + cr) * mp * vp0) / sum;
        const double loss = 0.5 * (mp * vp0 * vp0 + mf * vf0 * vf0 -
                                   mp * vp1 * vp1 - mf * vf1 * vf1);
        v[p] = Max(0.0, vp1);
        v[j] = Max(0.0, vf1);
        x[j] = x[p] - len[p] - kc.contact_gap_m;
        const bool first = !job->contacted[j];
        job->contacted[j] = 1;
        if (job->active[l]) {
          ++job->contacts[l];
          if (first && !job->hit[j]) {
            CrashRecord& c = job->crashes[l * (n - 1) + job->crash_count[l]++];
            c.car = i + 1;
            c.time_s = (job->steps[l] + 1) * dt;
            c.impact_speed_mps = impact;
            c.energy_loss_j = loss;
            c.striker_type = job->types[l * n + i];
            c.struck_type = job->types[l * n + i - 1];
            job->energy_loss_j[l] += loss;
          }
        }
        job->hit[p] = 1;
      }
    }

    // ---- Measure: min gap, min TTC and the surrogate safety measures
    // (ssm.h SsmAddLane: the same filters, the divisions and the root only
    // where a lane of the row passes them), every car stopped.
    uint64_t stopped[L];
    for (int l = 0; l < L; ++l) stopped[l] = Mask(v[l] < kc.v_stop_mps);
    for (int i = 1; i < n; ++i) {
      uint64_t any_ttc = 0, any_tet = 0, any_drac = 0, any_mttc = 0;
      for (int l = 0; l < L; ++l) {
        const int j = i * L + l, p = j - L;
        const double gap = x[p] - x[j] - len[p];
        gap_min[l] = Min(gap_min[l], gap);
        const double closing = v[j] - v[p];
        const double g = Max(gap, 0.0);
        any_ttc |= Mask((closing > 0.0) & (g < ttc_min[l] * closing));
        const bool pos = closing > 0.0;
        any_tet |= Mask(pos & (g <= thr * closing * (1.0 + kSlack)));
        any_drac |=
            Mask(pos & (gap > 0.0) &
                 (closing * closing >= 2.0 * gap * drac[l] * (1.0 - kSlack)));
        // MTTC: SsmAddLane's filters, before its root and division.
        const double da = a[j] - a[p];
        const double m = mttc[l];
        const double disc = closing * closing + 2.0 * da * g;
        const double q = 2.0 * g - m * closing;
        const bool skip =
            (m < kInf) &
            ((disc < 0.0) |
             ((q >= 0.0) & (m * m * disc <= q * q * (1.0 - kSlack))));
        any_mttc |= Mask((pos | (da > 0.0)) & !skip);
        stopped[l] &= Mask(v[j] < kc.v_stop_mps);
      }
      if ((any_ttc | any_tet) != 0) {
        for (int l = 0; l < L; ++l) {
          const int j = i * L + l, p = j - L;
          const double gap = x[p] - x[j] - len[p];
          const double closing = v[j] - v[p];
          const double g = Max(gap, 0.0);
          const double ttc = g / closing;
          ttc_min[l] = Sel((closing > 0.0) & (g < ttc_min[l] * closing),
                           Min(ttc_min[l], ttc), ttc_min[l]);
          const bool in = (closing > 0.0) &
                          (g <= thr * closing * (1.0 + kSlack)) & (ttc <= thr);
          tet[l] = Sel(in, tet[l] + dt, tet[l]);
          tit[l] = Sel(in, tit[l] + (thr - ttc) * dt, tit[l]);
        }
      }
      if (any_drac) {
        for (int l = 0; l < L; ++l) {
          const int j = i * L + l, p = j - L;
          const double gap = x[p] - x[j] - len[p];
          const double dv = v[j] - v[p];
          const bool pass = (dv > 0.0) & (gap > 0.0) &
                            (dv * dv >= 2.0 * gap * drac[l] * (1.0 - kSlack));
          const double d = dv * dv / (2.0 * gap);
          drac[l] = Sel(pass & (d > drac[l]), d, drac[l]);
        }
      }
      if (any_mttc) {
        for (int l = 0; l < L; ++l) {
          const int j = i * L + l, p = j - L;
          const double gap = x[p] - x[j] - len[p];
          const double dv = v[j] - v[p];
          const double s = Max(gap, 0.0);
          const double da = a[j] - a[p];
          const bool some = (dv > 0.0) | (da > 0.0);
          const double m = mttc[l];
          const double disc = dv * dv + 2.0 * da * s;
          const double q = 2.0 * s - m * dv;
          const bool skip =
              (m < kInf) &
              ((disc < 0.0) |
               ((q >= 0.0) & (m * m * disc <= q * q * (1.0 - kSlack))));
          // ModifiedTimeToCollision(gap, dv, da).
          const double denom = dv + __builtin_sqrt(disc);
          const double t = 2.0 * s / denom;
          const bool none =
              (disc < 0.0) | !(denom > 0.0) | ((da <= 0.0) & !(dv > 0.0));
          const double mt =
              Sel(s == 0.0, Sel(dv > 0.0, 0.0, kInf), Sel(none, kInf, t));
          mttc[l] = Sel(some & !skip & (mt < m), mt, m);
        }
      }
    }

    // ---- The lanes whose iteration ended: lane_done refills them.
    bool ended[L];
    uint64_t any_ended = 0;
    for (int l = 0; l < L; ++l) {
      const int steps = job->steps[l] + 1;
      job->steps[l] = steps;
      job->step[l] = static_cast<double>(steps);
      ended[l] =
          (job->active[l] != 0) & ((stopped[l] != 0) | (steps >= kc.max_steps));
      any_ended |= Mask(ended[l]);
    }
    if (++ring_slot == ring) ring_slot = 0;
    if (++hist_slot == hist) hist_slot = 0;
    if (!any_ended) continue;
    for (int l = 0; l < L; ++l) {
      if (ended[l] && !job->lane_done(job, l)) {
        job->cancelled = true;
        return;
      }
    }
  }
}

}  // namespace

#define SIMCORE_BATCH_CAT2(a, b) a##b
#define SIMCORE_BATCH_CAT(a, b) SIMCORE_BATCH_CAT2(a, b)
void SIMCORE_BATCH_CAT(DbKernel, SIMCORE_BATCH_SUFFIX)(Job* job) {
  RunKernel<DbRule>(job);
}
void SIMCORE_BATCH_CAT(SdKernel, SIMCORE_BATCH_SUFFIX)(Job* job) {
  RunKernel<SdRule>(job);
}
void SIMCORE_BATCH_CAT(SmcKernel, SIMCORE_BATCH_SUFFIX)(Job* job) {
  RunKernel<SmcRule>(job);
}
#undef SIMCORE_BATCH_CAT
#undef SIMCORE_BATCH_CAT2

}  // namespace simcore::batch

#endif  // SIMCORE_SRC_BATCH_KERNEL_H_
