// TKED's projected Gauss-Newton solver (docs/tked.md section 3), and the
// one-pass cost, gradient and Gauss-Newton Hessian of TkedProblem it runs on.
#include "tked_newton.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "simcore/models.h"

namespace simcore {

namespace {

// The size of the per-block scratch arrays: the block count when it is
// known at compile time (zeroing 64 slots per call cost more than the work
// on 4), else the registry's bound.
template <typename Blocks>
struct BlockSlots {
  static constexpr int value = 64;  // nb <= 50 (the registry's bound)
};
template <int N>
struct BlockSlots<std::integral_constant<int, N>> {
  static constexpr int value = N;
};

}  // namespace

double TkedProblem::CostGradientHessian(const double* z, double* grad,
                                        double* hessian) const {
  const double cost = Cost(z, grad);  // fills speed_, pos_, lin_speed_
  GaussNewtonHessian(hessian);
  return cost;
}

template <typename Blocks>
void TkedProblem::GaussNewtonHessianBody(double* hessian, Blocks blocks) const {
  const int nb = blocks;
  constexpr int kSlots = BlockSlots<Blocks>::value;
  const int m = static_cast<int>(group_.size());
  const int n = m * nb;
  const int h = horizon_;
  const int rows = h + 1;
  // Only the lower band of half-bandwidth 2 nb - 1 is written (zeroed first):
  // the block tridiagonal part, and the structural zeros the banded solver
  // reads.
  const int band = 2 * nb - 1;
  for (int j = 0; j < n; ++j) {
    std::fill_n(hessian + static_cast<size_t>(j) * n + j,
                std::min(n - j, band + 1), 0.0);
  }
  const size_t table = static_cast<size_t>(m) * rows * nb;
  if (gn_dv_.size() < table) {
    gn_dv_.resize(table);
    gn_dx_.resize(table);
  }
  const size_t one = static_cast<size_t>(rows) * nb;
  if (gn_free_dv_.size() != one) {
    // d v(j) / d z and d x(j) / d z of a car that does not stop: S and
    // dt sum_{i<j} S(i), row-major by step (once per problem size).
    // (The running sums are kept in locals: GCC 12 at -O3 miscompiled the
    // form that reads the previous row back from the table, leaving
    // d x / d z_b = 0 for b >= 1; the Hessian test against finite
    // differences caught it.)
    gn_free_dv_.assign(one, 0.0);
    gn_free_dx_.assign(one, 0.0);
    double v_prev[64] = {}, x_run[64] = {};  // nb <= 50 (the registry's bound)
    for (int j = 1; j <= h; ++j) {
      for (int b = 0; b < nb; ++b) {
        x_run[b] += dt_ * v_prev[b];
        v_prev[b] = speed_response_(j - 1, b);
        gn_free_dv_[j * nb + b] = v_prev[b];
        gn_free_dx_[j * nb + b] = x_run[b];
      }
    }
    // Per step, the blocks with a nonzero entry are a prefix 0..active - 1
    // (block b moves a car's speed from step block_start(b) + 2, its position
    // a step later): the Hessian's terms of the others are exact zeros, and
    // so are those of a car that stops (its tables are these, gated) and of
    // the HV behind (they lag the predecessor's). Row 1 has none.
    gn_active_.assign(rows, 0);
    for (int j = 1; j <= h; ++j) {
      for (int b = 0; b < nb; ++b) {
        if (gn_free_dv_[j * nb + b] != 0.0 || gn_free_dx_[j * nb + b] != 0.0)
          gn_active_[j] = b + 1;
      }
    }
  }
  // Per ICV: the tables through the stop's clip (the shared ones when it
  // does not stop within the horizon).
  if (gn_row_dv_.size() < static_cast<size_t>(m)) {
    gn_row_dv_.resize(m);
    gn_row_dx_.resize(m);
  }
  for (int r = 0; r < m; ++r) {
    const double* lin_r = lin_speed_.data() + r * h;
    bool stops = false;
    for (int j = 0; j < h && !stops; ++j) stops = !(lin_r[j] > 0.0);
    if (!stops) {
      gn_row_dv_[r] = gn_free_dv_.data();
      gn_row_dx_[r] = gn_free_dx_.data();
      continue;
    }
    double* dv = gn_dv_.data() + static_cast<size_t>(r) * one;
    double* dx = gn_dx_.data() + static_cast<size_t>(r) * one;
    std::fill_n(dv, nb, 0.0);
    std::fill_n(dx, nb, 0.0);
    double v_prev[kSlots] = {}, x_run[kSlots] = {};
    for (int j = 1; j <= h; ++j) {
      const bool moving = lin_r[j - 1] > 0.0;
      for (int b = 0; b < nb; ++b) {
        x_run[b] += dt_ * v_prev[b];
        v_prev[b] = moving ? gn_free_dv_[j * nb + b] : 0.0;
        dv[j * nb + b] = v_prev[b];
        dx[j * nb + b] = x_run[b];
      }
    }
    gn_row_dv_[r] = dv;
    gn_row_dx_[r] = dx;
  }
  // The HV behind the run (hv_model): its speed and position respond to the
  // last ICV's plan through eq. (1) and eq. (13), affinely between the gates
  // of the last Cost (the clamp of u, the stop). Forward sensitivities:
  //   du(j) = alpha (dv_p(j-1) - dv_h(j-1)) where the clamp passes (j >= 1)
  //   dv_h(j+1) = [v_lin > 0] (dv_h(j) + dt da(j)), dx_h(j+1) = dx_h(j) + dt
  //   dv_h(j), da(j+1) = c da(j) + (dt/tau) du(j).
  int hv_column = -1;
  const double* hv_dv = nullptr;
  const double* hv_dx = nullptr;
  for (const HvColumn& col : hv_columns_) {
    if (col.pred_column < 0) continue;
    hv_column = col.column;
    if (gn_hv_dv_.size() < one) {
      gn_hv_dv_.resize(one);
      gn_hv_dx_.resize(one);
    }
    double* dvh = gn_hv_dv_.data();
    double* dxh = gn_hv_dx_.data();
    const double* dvp = gn_row_dv_[col.pred_column];
    const double* gate_u = hv_gate_u_.data() + col.column * rows;
    const double* gate_v = hv_gate_v_.data() + col.column * rows;
    const double keep =
        (params_.kinematics.tau_s - dt_) / params_.kinematics.tau_s;
    const double gain_u = hv_alpha_ * dt_ / params_.kinematics.tau_s;
    // Locals carry the state from row to row (see the tables above).
    double da[kSlots] = {}, v_j[kSlots] = {}, v_back[kSlots] = {},
           x_j[kSlots] = {};
    std::fill_n(dvh, nb, 0.0);
    std::fill_n(dxh, nb, 0.0);
    for (int j = 0; j < h; ++j) {
      const bool pass_u = j >= 1 && gate_u[j] > 0.0;
      const bool moving = gate_v[j + 1] > 0.0;
      for (int b = 0; b < nb; ++b) {
        // v_j = dv_h(j), v_back = dv_h(j - 1), x_j = dx_h(j).
        const double du =
            pass_u ? gain_u * (dvp[(j - 1) * nb + b] - v_back[b]) : 0.0;
        const double v_next = moving ? v_j[b] + dt_ * da[b] : 0.0;
        x_j[b] += dt_ * v_j[b];
        da[b] = keep * da[b] + du;
        v_back[b] = v_j[b];
        v_j[b] = v_next;
        dvh[(j + 1) * nb + b] = v_next;
        dxh[(j + 1) * nb + b] = x_j[b];
      }
    }
    hv_dv = dvh;
    hv_dx = dxh;
    break;  // one HV behind a run at most
  }

  // F = m_f dv^2 / (2 max(s, s_min)) is a perspective function of (dv, s):
  // its Hessian there is 2 e e^T with e = a (grad dv - (dv / s) grad s),
  // a = sqrt(m_f / (2 max(s, s_min))) (the s term 0 where s <= s_min); dv and
  // s are affine in z between the gates. dv grows with v_f, s shrinks with
  // x_f; the reverse for the predecessor.
  const double s_min = params_.tked.s_min_m;
  const double* speed = speed_.data();
  const double* pos = pos_.data();
  // Per pair the sums over the steps are kept in nb x nb accumulators
  // (column-major) and added to the Hessian's blocks once.
  const int nbb = nb * nb;
  if (gn_acc_.size() < static_cast<size_t>(3 * nbb)) gn_acc_.resize(3 * nbb);
  double* acc_f = gn_acc_.data();  // lower triangle: sum 2 e_f e_f^T
  double* acc_p = acc_f + nbb;     // lower triangle: sum 2 e_p e_p^T
  double* acc_x = acc_p + nbb;     // full: sum 2 e_lo e_hi^T
  // acc += 2 u u^T, lower triangle, over the first k blocks (u's others are
  // 0).
  auto add_sym = [&](const double* u, double* acc, auto k) {
    for (int b2 = 0; b2 < static_cast<int>(k); ++b2) {
      const double w = 2.0 * u[b2];
      double* col = acc + b2 * nb;
      for (int b1 = b2; b1 < static_cast<int>(k); ++b1) col[b1] += w * u[b1];
    }
  };
  // acc += 2 u v^T, the same.
  auto add_outer = [&](const double* u, const double* v, double* acc, auto k) {
    for (int b2 = 0; b2 < static_cast<int>(k); ++b2) {
      const double w = 2.0 * v[b2];
      double* col = acc + b2 * nb;
      for (int b1 = 0; b1 < static_cast<int>(k); ++b1) col[b1] += w * u[b1];
    }
  };
  auto block = [&](int r, int c) {
    return hessian + static_cast<size_t>(c) * nb * n +
           static_cast<size_t>(r) * nb;
  };
  // A diagonal block's lower triangle += sign * acc's.
  auto flush_sym = [&](const double* acc, double* out) {
    for (int b2 = 0; b2 < nb; ++b2) {
      for (int b1 = b2; b1 < nb; ++b1)
        out[static_cast<size_t>(b2) * n + b1] += acc[b2 * nb + b1];
    }
  };
  double e_f[kSlots] = {}, e_p[kSlots] = {};
  for (const Pair& q : pairs_) {
    const int rf = q.follower < m ? q.follower : -1;
    const int rp = q.pred < m ? q.pred : -1;
    if (rf < 0 && rp < 0) continue;
    const bool hv_behind = q.follower == hv_column && rp >= 0;
    // Two ICVs of the run that both move throughout have the same tables,
    // so e_p = -e_f: one outer product serves the three blocks.
    const bool shared = rf >= 0 && rp >= 0 &&
                        gn_row_dv_[rf] == gn_row_dv_[rp] &&
                        gn_row_dx_[rf] == gn_row_dx_[rp];
    const double* v_p = speed + q.pred * rows;
    const double* v_f = speed + q.follower * rows;
    const double* x_p = pos + q.pred * rows;
    const double* x_f = pos + q.follower * rows;
    std::fill_n(acc_f, 3 * nbb, 0.0);
    bool any = false;
    for (int j = 1; j <= h; ++j) {
      const double dv = v_f[j] - v_p[j];
      if (!(dv > 0.0)) continue;
      any = true;
      const int k = gn_active_[j];
      if (k == 0) continue;
      // The step's terms over the first kk blocks (a compile-time count
      // for the default 4 blocks: unrolled).
      auto terms = [&](auto kc) {
        const int kk = kc;
        const double s = BumperGap(x_p[j], x_f[j], q.pred_length_m);
        const double se = std::max(s, s_min);
        const double a = std::sqrt(q.half_mass_kg / se);
        const double c = s > s_min ? a * dv / se : 0.0;
        if (rf >= 0) {
          const double* sv = gn_row_dv_[rf] + j * nb;
          const double* sx = gn_row_dx_[rf] + j * nb;
          for (int b = 0; b < kk; ++b) e_f[b] = a * sv[b] + c * sx[b];
          add_sym(e_f, acc_f, kc);
          if (shared) return;
        }
        if (rp >= 0) {
          const double* sv = gn_row_dv_[rp] + j * nb;
          const double* sx = gn_row_dx_[rp] + j * nb;
          if (hv_behind) {
            const double* hv = hv_dv + j * nb;
            const double* hx = hv_dx + j * nb;
            for (int b = 0; b < kk; ++b)
              e_p[b] = a * (hv[b] - sv[b]) + c * (hx[b] - sx[b]);
          } else {
            for (int b = 0; b < kk; ++b) e_p[b] = -(a * sv[b] + c * sx[b]);
          }
          add_sym(e_p, acc_p, kc);
        }
        if (rf >= 0 && rp >= 0) {
          if (rf > rp) {
            add_outer(e_f, e_p, acc_x, kc);
          } else {
            add_outer(e_p, e_f, acc_x, kc);
          }
        }
      };
      if constexpr (std::is_same_v<Blocks, int>) {
        terms(k);
      } else {
        static_assert(Blocks::value == 4);
        switch (k) {
          case 1:
            terms(std::integral_constant<int, 1>{});
            break;
          case 2:
            terms(std::integral_constant<int, 2>{});
            break;
          case 3:
            terms(std::integral_constant<int, 3>{});
            break;
          default:
            terms(std::integral_constant<int, 4>{});
            break;
        }
      }
    }
    if (!any) continue;
    if (rf >= 0) flush_sym(acc_f, block(rf, rf));
    if (rp >= 0) flush_sym(shared ? acc_f : acc_p, block(rp, rp));
    if (rf >= 0 && rp >= 0) {
      // The block below the diagonal of the two.
      double* out = rf > rp ? block(rf, rp) : block(rp, rf);
      for (int b2 = 0; b2 < nb; ++b2) {
        for (int b1 = 0; b1 < nb; ++b1) {
          out[static_cast<size_t>(b2) * n + b1] +=
              shared ? -acc_f[std::min(b1, b2) * nb + std::max(b1, b2)]
                     : acc_x[b2 * nb + b1];
        }
      }
    }
  }
  const double reg = params_.tked.regularization;
  for (int r = 0; r < m; ++r) {
    for (int b = 0; b < nb; ++b) {
      const int k = r * nb + b;
      hessian[static_cast<size_t>(k) * n + k] +=
          2.0 * reg * (block_start_[b + 1] - block_start_[b]);
    }
  }
}

void TkedProblem::BandHessian(double* hessian) const {
  // The default 4 blocks get a body with the block count known at compile
  // time (unrolled outer products); other counts the same body at run time.
  if (blocks_ == 4) {
    GaussNewtonHessianBody(hessian, std::integral_constant<int, 4>{});
  } else {
    GaussNewtonHessianBody(hessian, blocks_);
  }
}

void TkedProblem::GaussNewtonHessian(double* hessian) const {
  BandHessian(hessian);
  // Outside the band 0, the upper triangle the mirror of the lower.
  const int n = dimension();
  const int band = 2 * blocks_ - 1;
  for (int j = 0; j < n; ++j) {
    for (int i = j + band + 1; i < n; ++i) hessian[j * n + i] = 0.0;
    for (int i = j + 1; i < n; ++i) hessian[i * n + j] = hessian[j * n + i];
  }
}

double TkedNewtonSolver::ProjectedGradientNorm(int n, const double* z,
                                               const double* g,
                                               const double* lower,
                                               const double* upper) {
  double norm = 0.0;
  for (int i = 0; i < n; ++i) {
    const double p = std::clamp(z[i] - g[i], lower[i], upper[i]);
    norm = std::max(norm, std::abs(z[i] - p));
  }
  return norm;
}

namespace {

// In-place Cholesky of the symmetric n x n matrix of half-bandwidth w held as
// its lower band: ab[j * (w + 1) + (i - j)] = a(i, j) for i = j..j + w
// (entries past row n - 1 unused); false when it is not numerically positive
// definite. Right-looking: column k is scaled, then the triangle it updates
// (contiguous columns of the band) is updated at once. Every entry receives
// its subtractions L(i, k) L(j, k) in increasing k, as the left-looking form
// does, so the factor is the same bits; the inner loops run over contiguous
// memory and vectorize. last[k] (nondecreasing, >= k): the last row of
// column k that can be nonzero, the envelope of a block-tridiagonal matrix
// (a variable couples the variables of its own ICV and of the neighbours').
// The factor keeps the envelope (no fill beyond it), so the rows past it,
// exact zeros, are skipped: the same bits with fewer operations.
// Column k of BandCholesky with len (its rows past the diagonal) and the
// band's leading dimension known at compile time (unrolled; the same
// operations in the same order as the loops below).
template <int kLd, int kLen>
bool BandColumn(double* ck) {
  const double d = ck[0];
  if (!(d > 0.0)) return false;
  const double root = std::sqrt(d);
  ck[0] = root;
  for (int i = 1; i <= kLen; ++i) ck[i] /= root;
  for (int j = 1; j <= kLen; ++j) {
    double* cj = ck + j * kLd;
    const double lj = ck[j];
    for (int t = 0; t <= kLen - j; ++t) cj[t] -= ck[j + t] * lj;
  }
  return true;
}

bool BandCholesky(int n, int w, const int* last, double* ab) {
  const int ld = w + 1;
  if (ld == 8) {  // the default 4 blocks: half-bandwidth 7
    for (int k = 0; k < n; ++k) {
      double* ck = ab + static_cast<size_t>(k) * 8;
      bool ok = false;
      switch (std::min(7, last[k] - k)) {
        case 0:
          ok = BandColumn<8, 0>(ck);
          break;
        case 1:
          ok = BandColumn<8, 1>(ck);
          break;
        case 2:
          ok = BandColumn<8, 2>(ck);
          break;
        case 3:
          ok = BandColumn<8, 3>(ck);
          break;
        case 4:
          ok = BandColumn<8, 4>(ck);
          break;
        case 5:
          ok = BandColumn<8, 5>(ck);
          break;
        case 6:
          ok = BandColumn<8, 6>(ck);
          break;
        default:
          ok = BandColumn<8, 7>(ck);
          break;
      }
      if (!ok) return false;
    }
    return true;
  }
  for (int k = 0; k < n; ++k) {
    double* ck = ab + static_cast<size_t>(k) * ld;
    const double d = ck[0];
    if (!(d > 0.0)) return false;
    const double root = std::sqrt(d);
    ck[0] = root;
    const int len = std::min(w, last[k] - k);  // rows k + 1..k + len
    for (int i = 1; i <= len; ++i) ck[i] /= root;
    for (int j = 1; j <= len; ++j) {
      // Column k + j, rows k + j..k + len: a(k + j + t, k + j) -= L(k + j + t,
      // k) L(k + j, k).
      double* cj = ab + static_cast<size_t>(k + j) * ld;
      const double lj = ck[j];
      const double* li = ck + j;
      const int rows = len - j;
      for (int t = 0; t <= rows; ++t) cj[t] -= li[t] * lj;
    }
  }
  return true;
}

// Solves L L^T x = b in place (b becomes x), L from BandCholesky with the
// same envelope. Forward by columns, backward by rows, each within the
// envelope: every b(i) gets its products L(i, k) b(k) subtracted in
// increasing k, then is divided, as in the row-oriented substitution over
// the whole band (the products past the envelope are exact zeros), so x is
// the same bits.
void BandCholeskySolve(int n, int w, const int* last, const double* ab,
                       double* b) {
  const int ld = w + 1;
  for (int k = 0; k < n; ++k) {
    const double* ck = ab + static_cast<size_t>(k) * ld;
    b[k] /= ck[0];
    const double bk = b[k];
    const int len = std::min(w, last[k] - k);
    for (int t = 1; t <= len; ++t) b[k + t] -= ck[t] * bk;
  }
  for (int i = n - 1; i >= 0; --i) {
    const double* ci = ab + static_cast<size_t>(i) * ld;
    double s = b[i];
    const int len = std::min(w, last[i] - i);
    for (int t = 1; t <= len; ++t) s -= ci[t] * b[i + t];
    b[i] = s / ci[0];
  }
}

}  // namespace

void TkedNewtonSolver::ActiveSet(int n, const double* lower,
                                 const double* upper) {
  // Bertsekas' epsilon-active set: a variable within kNearBound of a bound
  // its gradient pushes it to moves onto the bound and is held there; a
  // Newton step taken with it free would be cut by the projection, and the
  // line search would crawl.
  constexpr double kNearBound = 1e-2;  // [m/s^2]
  const double* z = trial_.data();
  const double* g = grad_.data();
  free_.clear();
  held_.clear();
  held_decrement_ = 0.0;
  for (int i = 0; i < n; ++i) {
    step_[i] = 0.0;
    if (z[i] <= lower[i] + kNearBound && g[i] > 0.0) {
      step_[i] = lower[i] - z[i];
    } else if (z[i] >= upper[i] - kNearBound && g[i] < 0.0) {
      step_[i] = upper[i] - z[i];
    } else {
      free_.push_back(i);
      continue;
    }
    if (step_[i] != 0.0) held_.push_back(i);
    held_decrement_ -= g[i] * step_[i];
  }
}

double TkedNewtonSolver::NewtonStep(int n, int band, const double* lower,
                                    const double* upper) {
  // The active set: variables at a bound whose gradient points out of the box
  // stay there (step 0); the others take the reduced Newton step.
  ActiveSet(n, lower, upper);
  const double* g = grad_.data();
  const int nf = static_cast<int>(free_.size());
  if (nf == 0) return held_decrement_;
  // hess_ holds the lower band only (BandHessian): entry (i, j), i >= j,
  // within the band.
  auto lower_entry = [&](int i, int j) {
    if (i < j) std::swap(i, j);
    return i - j > band ? 0.0 : hess_[static_cast<size_t>(j) * n + i];
  };
  // Damping only when the reduced Hessian is (numerically) singular: with
  // rho = 0 a block without influence has a zero row.
  double damping = 0.0;
  // The factor of the last step serves again when the matrix it factored is
  // the same: the same Hessian, free set and Marquardt damping (the step after
  // a full Newton step, tested on the Hessian of the plan before it; the
  // damping is a function of the matrix, so the factor is the same bits).
  const bool reuse = factor_hessian_ == hessian_version_ &&
                     factor_marquardt_ == marquardt_ && factor_free_ == free_;
  for (int attempt = 0; attempt < 8 && !reuse; ++attempt) {
    // The band of the block-tridiagonal Hessian (dropping variables keeps
    // it within the band).
    // Into band storage (column c: rows c..c + band).
    const int ld = band + 1;
    for (int c = 0; c < nf; ++c) {
      const int r1 = std::min(nf - 1, c + band);
      const int fc = free_[c];
      const double* col = hess_.data() + static_cast<size_t>(fc) * n;
      double* out = reduced_.data() + static_cast<size_t>(c) * ld;
      if (nf == n) {
        std::copy(col + c, col + r1 + 1, out);
      } else {
        for (int r = c; r <= r1; ++r) {
          const int fr = free_[r];
          out[r - c] = fr - fc > band ? 0.0 : col[fr];
        }
      }
      out[0] += damping + marquardt_ * col[fc];
    }
    if (attempt == 0) {
      // The envelope: the free variables up to the end of the next ICV's
      // blocks (free_ ascending).
      const int nb = (band + 1) / 2;
      for (int c = 0, r = 0; c < nf; ++c) {
        const int end = (free_[c] / nb + 2) * nb;  // first variable beyond
        r = std::max(r, c);
        while (r + 1 < nf && free_[r + 1] < end && r + 1 <= c + band) ++r;
        envelope_[c] = r;
      }
    }
    if (BandCholesky(nf, band, envelope_.data(), reduced_.data())) {
      factor_hessian_ = hessian_version_;
      factor_marquardt_ = marquardt_;
      factor_free_ = free_;
      break;
    }
    factor_hessian_ = -1;
    if (damping == 0.0) {
      double max_diag = 0.0;
      for (int i : free_)
        max_diag = std::max(max_diag, hess_[static_cast<size_t>(i) * n + i]);
      damping = 1e-10 * max_diag + 1e-12;
    } else {
      damping *= 100.0;
    }
    if (attempt == 7) return 0.0;
  }
  // The held variables' move, through the Hessian's coupling: the free ones
  // solve H_FF d_F = -(g_F + H_FA d_A).
  for (int c = 0; c < nf; ++c) {
    double coupled = 0.0;
    for (int i : held_) coupled += lower_entry(free_[c], i) * step_[i];
    rhs_[c] = -g[free_[c]] - coupled;
  }
  BandCholeskySolve(nf, band, envelope_.data(), reduced_.data(), rhs_.data());
  double decrement = held_decrement_;
  for (int c = 0; c < nf; ++c) {
    step_[free_[c]] = rhs_[c];
    decrement -= g[free_[c]] * rhs_[c];
  }
  return std::max(decrement, 0.0);
}

TkedNewtonResult TkedNewtonSolver::Solve(const TkedProblem& problem,
                                         const double* lower,
                                         const double* upper, double* z) {
  const int n = problem.dimension();
  const int band = 2 * problem.blocks() - 1;
  const size_t nn = static_cast<size_t>(n) * n;
  if (hess_.size() < nn) {
    grad_.resize(n);
    trial_grad_.resize(n);
    trial_.resize(n);
    step_.resize(n);
    rhs_.resize(n);
    free_.reserve(n);
    held_.reserve(n);
    factor_free_.reserve(n);
    envelope_.resize(n);
    hess_.resize(nn);
  }
  // The reduced Hessian's factor in band storage: n columns of band + 1.
  const size_t banded = static_cast<size_t>(n) * (band + 1);
  if (reduced_.size() < banded) reduced_.resize(banded);
  // trial_ holds the current plan; the line search writes its candidates to z.
  std::copy_n(z, n, trial_.data());
  TkedNewtonResult result;
  const int budget = tked_.max_evaluations;
  const double ftol = tked_.ftol_rel, xtol = tked_.xtol_rel;
  marquardt_ = 0.0;
  double f = problem.Cost(trial_.data(), grad_.data());
  result.evaluations = 1;
  // The early exit without a Hessian: the danger's part of the Hessian is
  // positive semidefinite, so the reduced Hessian is at least the
  // regularization's 2 rho n_b on its diagonal, and with lambda = 2 rho
  // min_b n_b the Newton step on the free variables has |d_F| <= |g_F| /
  // lambda and its decrement g_F . H_FF^-1 g_F <= |g_F|^2 / lambda. When
  // those bounds already pass the optimality test below (and no variable is
  // moved onto a bound), so does the step itself, and the plan it would
  // return is this one. The same test runs after every step, before the
  // Newton step that would decide it (one banded Cholesky saved where it
  // passes; the records are the same).
  const double lambda = problem.min_regularization_curvature();
  auto optimal_without_hessian = [&] {
    if (!(lambda > 0.0) || !std::isfinite(f)) return false;
    ActiveSet(n, lower, upper);
    if (!held_.empty()) return false;
    double g2 = 0.0, plan_max = 0.0;
    for (int i : free_) g2 += grad_[i] * grad_[i];
    for (int i = 0; i < n; ++i)
      plan_max = std::max(plan_max, std::abs(trial_[i]));
    return 0.5 * g2 / lambda <= ftol * std::abs(f) ||
           std::sqrt(g2) / lambda <= xtol * plan_max;
  };
  if (optimal_without_hessian()) {
    std::copy_n(trial_.data(), n, z);
    result.converged = true;
    result.cost = f;
    return result;
  }
  problem.BandHessian(hess_.data());
  ++hessian_version_;
  bool fresh = true;  // hess_ is at the current plan
  constexpr double kArmijo = 1e-4;
  constexpr int kHalvings = 30;
  while (std::isfinite(f)) {
    if (!fresh && optimal_without_hessian()) {
      result.converged = true;
      break;
    }
    double decrement = NewtonStep(n, band, lower, upper);
    // The optimality test: the quadratic model promises at most ftol_rel of
    // the cost, or its step is below xtol_rel of the plan. With a Hessian of
    // an earlier plan, a failed test first refreshes it.
    auto optimal = [&] {
      double step_max = 0.0, plan_max = 0.0;
      for (int i = 0; i < n; ++i) {
        step_max = std::max(step_max, std::abs(step_[i]));
        plan_max = std::max(plan_max, std::abs(trial_[i]));
      }
      return 0.5 * decrement <= ftol * std::abs(f) ||
             step_max <= xtol * plan_max || step_max == 0.0;
    };
    // A damped step is short by construction: the test then uses the
    // undamped one.
    auto optimal_undamped = [&] {
      if (!optimal()) return false;
      if (marquardt_ == 0.0) return true;
      const double damped = marquardt_;
      marquardt_ = 0.0;
      decrement = NewtonStep(n, band, lower, upper);
      const bool yes = optimal();
      marquardt_ = damped;
      if (!yes) decrement = NewtonStep(n, band, lower, upper);
      return yes;
    };
    if (optimal_undamped()) {
      result.converged = true;
      break;
    }
    if (!fresh) {
      problem.BandHessian(hess_.data());  // the last Cost was here
      ++hessian_version_;
      fresh = true;
      decrement = NewtonStep(n, band, lower, upper);
      if (optimal_undamped()) {
        result.converged = true;
        break;
      }
    }
    // Projected line search from alpha = 1, halving, Armijo on the projected
    // arc: J(P[z + alpha d]) <= J(z) + c g . (P[z + alpha d] - z). Should the
    // Newton arc give no decrease (the projection can spoil it, and the cost
    // has kinks), the diagonally scaled gradient gets one try.
    bool accepted = false;
    int halvings = 0;
    double f_new = f;
    for (int direction = 0; direction < 2 && !accepted; ++direction) {
      if (direction == 1) {
        for (int i = 0; i < n; ++i) {
          const double d = hess_[static_cast<size_t>(i) * n + i];
          step_[i] = -grad_[i] / (d > 0.0 ? d : 1.0);
        }
      }
      double alpha = 1.0;
      for (int t = 0; t <= kHalvings && result.evaluations < budget; ++t) {
        double slope = 0.0;
        for (int i = 0; i < n; ++i) {
          z[i] = std::clamp(trial_[i] + alpha * step_[i], lower[i], upper[i]);
          slope += grad_[i] * (z[i] - trial_[i]);
        }
        if (!(slope < 0.0)) break;  // no descent left along the arc
        const double ft =
            problem.Cost(z, t == 0 ? trial_grad_.data() : nullptr);
        ++result.evaluations;
        if (std::isfinite(ft) && ft <= f + kArmijo * slope) {
          if (t > 0) {
            if (result.evaluations >= budget) break;
            problem.Cost(z, trial_grad_.data());
            ++result.evaluations;
          }
          f_new = ft;
          accepted = true;
          halvings = direction == 0 ? t : kHalvings;
          break;
        }
        alpha *= 0.5;
      }
    }
    if (!accepted) {
      if (result.evaluations >= budget) break;
      // No decrease along either arc at the line search's resolution: the
      // plan is stationary as far as this cost can tell (a kink).
      result.converged = true;
      result.stalled = true;
      break;
    }
    // Levenberg-Marquardt: a step the line search had to cut means the
    // Gauss-Newton model overshoots (large residuals, near contact); damp the
    // next steps by the cuts, and relax the damping after full steps.
    if (halvings > 0) {
      marquardt_ = std::max(marquardt_, 1e-3) *
                   static_cast<double>(1 << std::min(halvings, 20));
    } else {
      marquardt_ = marquardt_ < 1e-6 ? 0.0 : 0.25 * marquardt_;
    }
    // NLopt's own stops, on the progress made: the cost changed by at most
    // ftol_rel of it, or every variable by at most xtol_rel of it (the
    // Hessian is exact only where no HV follows the run and no car is
    // predicted to stop, so near contact the decrement test alone can need
    // many steps).
    bool small_step = true;
    for (int i = 0; i < n && small_step; ++i)
      small_step = std::abs(z[i] - trial_[i]) <= xtol * std::abs(z[i]);
    const bool small_decrease = f - f_new <= ftol * std::abs(f_new);
    std::copy_n(z, n, trial_.data());
    grad_.swap(trial_grad_);
    f = f_new;
    fresh = false;
    ++result.iterations;
    if (small_step || small_decrease) {
      result.converged = true;
      break;
    }
    if (result.evaluations >= budget) break;
  }
  std::copy_n(trial_.data(), n, z);
  result.cost = f;
  return result;
}

}  // namespace simcore
