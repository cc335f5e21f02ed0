#include "tked_problem.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "hv_paper.h"
#include "simcore/catalogue.h"
#include "simcore/models.h"

namespace simcore {

TkedProblem::TkedProblem(const Params& params) : params_(params) {
  dt_ = params.time.dt_s;
  horizon_ =
      std::max(1, static_cast<int>(std::lround(params.tked.horizon_s / dt_)));
  blocks_ = std::clamp(params.tked.blocks, 1, horizon_);
  block_start_.resize(blocks_ + 1);
  for (int b = 0; b <= blocks_; ++b) block_start_[b] = b * horizon_ / blocks_;

  // Eq. (13) from rest, a_des = 1 during block b: v(j) for j = 1..H.
  const double tau = params.kinematics.tau_s;
  const double keep = (tau - dt_) / tau;  // a(k+1) = keep a(k) + gain a_des(k)
  const double gain = dt_ / tau;
  speed_response_.setZero(horizon_, blocks_);
  for (int b = 0; b < blocks_; ++b) {
    double v = 0.0, a = 0.0;
    for (int l = 0; l < horizon_; ++l) {
      const double u =
          (l >= block_start_[b] && l < block_start_[b + 1]) ? 1.0 : 0.0;
      v += a * dt_;
      a = keep * a + gain * u;
      speed_response_(l, b) = v;
    }
  }
  // Free response: v(j) = v(0) + a(0) * dt * sum_{i<j} keep^i.
  hv_alpha_ = params.hv.sensitivity_per_s.mean;
  hv_delay_ = hv_paper::ReactionSteps(params.hv.reaction_time_s.mean, dt_);
  free_accel_sum_.resize(horizon_);
  double sum = 0.0, power = 1.0;
  for (int j = 1; j <= horizon_; ++j) {
    sum += power * dt_;
    power *= keep;
    free_accel_sum_(j - 1) = sum;
  }
}

int TkedProblem::Column(int car) const {
  for (size_t c = 0; c < cars_.size(); ++c) {
    if (cars_[c] == car) return static_cast<int>(c);
  }
  return -1;
}

void TkedProblem::Build(const StepView& view, std::span<const int> group,
                        const double* previous_plan) {
  const Platoon& p = *view.platoon;
  const int n = view.n;
  const int m = static_cast<int>(group.size());
  group_.assign(group.begin(), group.end());
  cars_.assign(group.begin(), group.end());
  for (int g : group) {
    for (int nb : {g - 1, g + 1}) {
      if (nb >= 0 && nb < n && Column(nb) < 0) cars_.push_back(nb);
    }
  }
  // Eq. (11): the pairs (g - 1, g) and (g, g + 1), each once (keyed by the
  // follower).
  pairs_.clear();
  for (int g : group) {
    for (int f : {g, g + 1}) {
      if (f < 1 || f >= n) continue;
      const int pc = Column(f - 1), fc = Column(f);
      bool seen = false;
      for (const Pair& q : pairs_) seen = seen || q.follower == fc;
      if (!seen)
        pairs_.push_back({pc, fc, 0.5 * p.mass_kg[f], p.length_m[f - 1]});
    }
  }
  max_decel_.resize(m);
  for (int r = 0; r < m; ++r) max_decel_[r] = p.max_decel_mps2[group[r]];

  const int cols = static_cast<int>(cars_.size());
  const int rows = horizon_ + 1;
  // The tables are column-major with H + 1 rows, so a table with more
  // columns than this group needs serves it unchanged: they only grow (no
  // allocation once the largest group has been seen).
  const int cap = std::max(cols, static_cast<int>(fixed_speed_.cols()));
  if (free_speed_.cols() < m) free_speed_.resize(rows, m);
  for (int r = 0; r < m; ++r) {
    const int i = group[r];
    free_speed_(0, r) = view.v_mps[i];
    free_speed_.col(r).tail(horizon_) =
        Eigen::VectorXd::Constant(horizon_, view.v_mps[i]) +
        view.a_mps2[i] * free_accel_sum_;
  }
  // Open-loop cars: eq. (13) at constant acceleration, speeds kept >= 0.
  fixed_speed_.setZero(rows, cap);
  fixed_pos_.setZero(rows, cap);
  for (int c = 0; c < cols; ++c) {
    const int i = cars_[c];
    fixed_speed_(0, c) = view.v_mps[i];
    fixed_pos_(0, c) = view.x_m[i];
    if (c < m) continue;
    const double a = view.a_mps2[i];
    for (int j = 1; j < rows; ++j) {
      fixed_pos_(j, c) = fixed_pos_(j - 1, c) + fixed_speed_(j - 1, c) * dt_;
      fixed_speed_(j, c) = std::max(0.0, fixed_speed_(j - 1, c) + a * dt_);
    }
  }
  hv_columns_.clear();
  // A driver model whose rule TKED does not predict (the driver catalogue's
  // tked_predicts_model) leaves its HVs open loop (docs/tked.md section 1).
  if (params_.tked.hv_prediction == TkedHvPrediction::kHvModel &&
      DriverModelInfoOf(params_.hv.model).tked_predicts_model) {
    BuildHvColumns(view, previous_plan);
  }
  speed_ = fixed_speed_;
  pos_ = fixed_pos_;
  if (grad_v_.cols() != cap) {
    grad_v_.setZero(rows, cap);
    grad_x_.setZero(rows, cap);
  }
  if (lin_speed_.cols() < m) {
    lin_speed_.resize(horizon_, m);
    grad_lin_.resize(horizon_, m);
  }
}

// The onset of each HV neighbour is fixed here, once per solve, so that the
// cost stays a smooth function of the plan (an onset that moved with the plan
// would make it jump): from the HV's reaction clock if it has started, else
// from the step at which the warm start turns its predecessor's lights on.
void TkedProblem::BuildHvColumns(const StepView& view,
                                 const double* previous_plan) {
  const Platoon& p = *view.platoon;
  const int m = static_cast<int>(group_.size());
  const int cols = static_cast<int>(cars_.size());
  const int rows = horizon_ + 1;
  const int never = horizon_ + 1;
  // The HV model's own readings and rules (hv_paper.h).
  const hv_paper::Settings hv = hv_paper::SettingsOf(params_);
  const bool delayed = hv.delayed;
  const bool commanded = hv.commanded_lights;
  const double keep =
      (params_.kinematics.tau_s - dt_) / params_.kinematics.tau_s;
  const double gain = dt_ / params_.kinematics.tau_s;
  for (int c = m; c < cols; ++c) {
    const int h = cars_[c];
    if (view.type[h] != VehicleType::kHV) continue;
    HvColumn col{c,     -1,
                 never, view.v_prev_mps ? view.v_prev_mps[h] : view.v_mps[h],
                 0.0,   p.max_decel_mps2[h]};
    const int pred = h - 1;
    col.pred_v_prev =
        view.v_prev_mps ? view.v_prev_mps[pred] : view.v_mps[pred];
    const int pc = Column(pred);
    if (pc >= 0 && pc < m) col.pred_column = pc;
    const int cue = view.cue_step ? view.cue_step[h] : -1;
    if (delayed) {
      col.onset = 0;  // eq. (1) acts throughout (the delay is not modelled)
    } else if (cue >= 0) {
      col.onset = std::max(0, cue + hv_delay_ - view.step);
    } else if (col.pred_column >= 0 && previous_plan) {
      // The predecessor's lights under the warm start: sensed at step j + 1
      // after a braking command at j, or at the first j with a(j) < -b.
      const double* z = previous_plan + col.pred_column * blocks_;
      double a = view.a_mps2[pred];
      for (int b = 0, j = 0; b < blocks_ && col.onset == never; ++b) {
        for (; j < block_start_[b + 1]; ++j) {
          if ((commanded || j > 0) && hv_paper::BrakeLightsOn(hv, a, z[b])) {
            col.onset = std::min(never, (commanded ? j + 1 : j) + hv_delay_);
            break;
          }
          a = keep * a + gain * z[b];
        }
      }
    }
    hv_columns_.push_back(col);
  }
  if (hv_columns_.empty()) return;
  if (hv_acc_.cols() < cols) {
    hv_acc_.setZero(rows, cols);
    hv_gate_u_.setZero(rows, cols);
    hv_gate_v_.setZero(rows, cols);
  }
  adj_v_.resize(rows);
  adj_x_.resize(rows);
  adj_a_.resize(rows);
  hv_pred_speed_.resize(rows);
  double* vp = hv_pred_speed_.data();
  for (const HvColumn& col : hv_columns_) {
    const int h = cars_[col.column];
    hv_acc_(0, col.column) = view.a_mps2[h];
    if (col.pred_column >= 0) {
      // Under the zero plan (for ZeroPlanIsOptimal; Cost redoes it per plan).
      for (int j = 0; j < rows; ++j)
        vp[j] = std::max(free_speed_(j, col.pred_column), 0.0);
    } else {
      // The predecessor outside the group: open loop at its acceleration.
      const int pred = h - 1;
      vp[0] = view.v_mps[pred];
      for (int j = 1; j < rows; ++j)
        vp[j] = std::max(0.0, vp[j - 1] + view.a_mps2[pred] * dt_);
    }
    PredictHv(col, vp, col.pred_v_prev, fixed_speed_.data() + col.column * rows,
              fixed_pos_.data() + col.column * rows);
  }
}

void TkedProblem::PredictHv(const HvColumn& col, const double* vp,
                            double vp_prev, double* speed, double* pos) const {
  const int rows = horizon_ + 1;
  const int c = col.column;
  const double keep =
      (params_.kinematics.tau_s - dt_) / params_.kinematics.tau_s;
  const double gain = dt_ / params_.kinematics.tau_s;
  const double a_max = params_.kinematics.a_max_mps2;
  double* acc = hv_acc_.data() + c * rows;
  double* gate_u = hv_gate_u_.data() + c * rows;
  double* gate_v = hv_gate_v_.data() + c * rows;
  for (int j = 0; j < horizon_; ++j) {
    double u = 0.0;
    gate_u[j] = 0.0;
    if (j >= col.onset) {
      // Eq. (1), speeds one step back (docs/model.md section 4).
      hv_paper::LaneView lane;
      lane.reacting = true;
      lane.v_pred_mps = j == 0 ? vp_prev : vp[j - 1];
      lane.v_mps = j == 0 ? col.v_prev : speed[j - 1];
      u = hv_paper::Command(hv_alpha_, lane);
      if (u <= -col.max_decel) {
        u = -col.max_decel;
      } else if (u >= a_max) {
        u = a_max;
      } else {
        gate_u[j] = 1.0;
      }
    }
    const double v_lin = speed[j] + dt_ * acc[j];
    speed[j + 1] = std::max(v_lin, 0.0);
    gate_v[j + 1] = v_lin > 0.0 ? 1.0 : 0.0;
    pos[j + 1] = pos[j] + dt_ * speed[j];
    acc[j + 1] = keep * acc[j] + gain * u;
  }
}

void TkedProblem::BackpropHv(const HvColumn& col) const {
  const int rows = horizon_ + 1;
  const int c = col.column;
  const double keep =
      (params_.kinematics.tau_s - dt_) / params_.kinematics.tau_s;
  const double gain = dt_ / params_.kinematics.tau_s;
  const double* gate_u = hv_gate_u_.data() + c * rows;
  const double* gate_v = hv_gate_v_.data() + c * rows;
  double* gv = grad_v_.data();
  const double* gx = grad_x_.data() + c * rows;
  double* lv = adj_v_.data();
  double* lx = adj_x_.data();
  double* la = adj_a_.data();
  for (int j = 0; j < rows; ++j) {
    lv[j] = gv[c * rows + j];
    lx[j] = gx[j];
    la[j] = 0.0;
  }
  double* gv_pred = gv + col.pred_column * rows;
  // Reverse of PredictHv's step j: lv, lx, la of j + 1 are complete here.
  for (int j = horizon_ - 1; j >= 0; --j) {
    lx[j] += lx[j + 1];
    lv[j] += dt_ * lx[j + 1];
    if (gate_v[j + 1] > 0.0) {
      lv[j] += lv[j + 1];
      la[j] += dt_ * lv[j + 1];
    }
    la[j] += keep * la[j + 1];
    if (gate_u[j] > 0.0 && j >= 1) {
      const double t = hv_alpha_ * gain * la[j + 1];
      gv_pred[j - 1] += t;
      lv[j - 1] -= t;
    }
  }
}

std::vector<double> TkedProblem::PredictedSpeeds(const double* z,
                                                 int car) const {
  Cost(z, nullptr);
  const int c = Column(car);
  const int rows = horizon_ + 1;
  std::vector<double> v(rows, 0.0);
  for (int j = 0; j < rows && c >= 0; ++j) v[j] = speed_(j, c);
  return v;
}

int TkedProblem::PredictedOnset(int car) const {
  const int c = Column(car);
  for (const HvColumn& q : hv_columns_) {
    if (q.column == c) return q.onset;
  }
  return -1;
}

void TkedProblem::Bounds(std::vector<double>* lower,
                         std::vector<double>* upper) const {
  const int m = static_cast<int>(group_.size());
  lower->resize(dimension());
  upper->resize(dimension());
  for (int r = 0; r < m; ++r) {
    for (int b = 0; b < blocks_; ++b) {
      (*lower)[r * blocks_ + b] = -max_decel_[r];
      (*upper)[r * blocks_ + b] = params_.kinematics.a_max_mps2;
    }
  }
}

bool TkedProblem::ZeroPlanIsOptimal() const {
  // F > 0 exactly when v_f > v_p (1 / max(s, s_min) > 0), so only the speeds of
  // the zero plan matter: the ICVs' free response (clipped at 0) and the
  // open-loop cars' predictions.
  const int m = static_cast<int>(group_.size());
  const int rows = horizon_ + 1;
  auto speed = [&](int col, int j) {
    return col < m ? std::max(free_speed_(j, col), 0.0) : fixed_speed_(j, col);
  };
  for (const Pair& q : pairs_) {
    for (int j = 1; j < rows; ++j) {
      if (speed(q.follower, j) > speed(q.pred, j)) return false;
    }
  }
  return true;
}

double TkedProblem::Cost(const double* z, double* grad) const {
  // Plain loops over column-major tables: the matrices are small (H = 20 rows),
  // where Eigen's blocked products cost more than they save.
  const int m = static_cast<int>(group_.size());
  const int h = horizon_;
  const int rows = h + 1;
  const double* response = speed_response_.data();  // H x blocks
  double* lin = lin_speed_.data();                  // H x m
  double* speed = speed_.data();
  double* pos = pos_.data();
  for (int r = 0; r < m; ++r) {
    // Eq. (13) is linear: v_lin(j) = v_free(j) + (S z_r)(j), j = 1..H.
    double* lin_r = lin + r * h;
    const double* free_r = free_speed_.data() + r * rows + 1;
    for (int j = 0; j < h; ++j) lin_r[j] = free_r[j];
    for (int b = 0; b < blocks_; ++b) {
      const double u = z[r * blocks_ + b];
      const double* s_b = response + b * h;
      for (int j = block_start_[b]; j < h; ++j) lin_r[j] += s_b[j] * u;
    }
    // Speeds stop at 0; positions integrate the clipped speeds (x += v dt).
    double* v_r = speed + r * rows;
    double* x_r = pos + r * rows;
    for (int j = 1; j <= h; ++j) {
      v_r[j] = std::max(lin_r[j - 1], 0.0);
      x_r[j] = x_r[j - 1] + dt_ * v_r[j - 1];
    }
  }

  // HVs behind the group (hv_model): eq. (1) on the predicted ICV speeds.
  for (const HvColumn& col : hv_columns_) {
    if (col.pred_column < 0) continue;
    PredictHv(col, speed + col.pred_column * rows, col.pred_v_prev,
              speed + col.column * rows, pos + col.column * rows);
  }

  // Eq. (8) summed over eq. (11)'s pairs and the predicted steps 1..H.
  const double s_min = params_.tked.s_min_m;
  double cost = 0.0;
  double* grad_v = grad_v_.data();
  double* grad_x = grad_x_.data();
  if (grad) {
    // The columns of this group (the tables may be wider, see Build).
    const size_t used = static_cast<size_t>(rows) * cars_.size();
    std::fill_n(grad_v, used, 0.0);
    std::fill_n(grad_x, used, 0.0);
  }
  for (const Pair& q : pairs_) {
    const double* v_p = speed + q.pred * rows;
    const double* v_f = speed + q.follower * rows;
    const double* x_p = pos + q.pred * rows;
    const double* x_f = pos + q.follower * rows;
    for (int j = 1; j <= h; ++j) {
      const double dv = v_f[j] - v_p[j];
      if (!(dv > 0.0)) continue;
      const double s = BumperGap(x_p[j], x_f[j], q.pred_length_m);
      const double inv_s = 1.0 / std::max(s, s_min);
      const double f = q.half_mass_kg * inv_s * dv * dv;
      cost += f;
      if (!grad) continue;
      const double df_dv = 2.0 * q.half_mass_kg * inv_s * dv;  // d F / d v_f
      grad_v[q.follower * rows + j] += df_dv;
      grad_v[q.pred * rows + j] -= df_dv;
      if (s > s_min) {
        const double df_ds = -f * inv_s;  // d F / d s
        grad_x[q.pred * rows + j] += df_ds;
        grad_x[q.follower * rows + j] -= df_ds;
      }
    }
  }

  const double reg = params_.tked.regularization;
  for (int r = 0; reg > 0.0 && r < m; ++r) {
    for (int b = 0; b < blocks_; ++b) {
      const double u = z[r * blocks_ + b];
      cost += reg * (block_start_[b + 1] - block_start_[b]) * u * u;
    }
  }
  if (!grad) return cost;

  // Through the HVs' recurrence into their predecessors' speeds.
  for (const HvColumn& col : hv_columns_) {
    if (col.pred_column >= 0) BackpropHv(col);
  }

  double* chain = grad_lin_.data();  // H x m: d cost / d v_lin(j)
  for (int r = 0; r < m; ++r) {
    // x(i) = x(0) + dt * sum_{j<i} v(j): d cost / d v(j) gains dt * sum_{i>j}
    // dF/dx(i). The clip v = max(v_lin, 0) passes the gradient only where v_lin
    // > 0.
    const double* lin_r = lin + r * h;
    const double* gv_r = grad_v + r * rows;
    const double* gx_r = grad_x + r * rows;
    double* chain_r = chain + r * h;
    double tail = 0.0;  // sum_{i>j} d cost / d x(i)
    for (int j = h; j >= 1; --j) {
      chain_r[j - 1] = lin_r[j - 1] > 0.0 ? gv_r[j] + dt_ * tail : 0.0;
      tail += gx_r[j];
    }
    // d cost / d z_rb = sum_j S(j, b) chain(j), plus the regularization's 2 reg
    // n_b z.
    for (int b = 0; b < blocks_; ++b) {
      const double* s_b = response + b * h;
      double sum = 0.0;
      for (int j = block_start_[b]; j < h; ++j) sum += s_b[j] * chain_r[j];
      const int k = r * blocks_ + b;
      grad[k] =
          sum + 2.0 * reg * (block_start_[b + 1] - block_start_[b]) * z[k];
    }
  }
  return cost;
}

}  // namespace simcore
