// TKED's optimisation problem, eqs. (8)-(11) (docs/model.md section 5): the
// prediction, the cost and its exact gradient, on Eigen only. The controller
// that solves it with NLopt is tked_controller.cc. docs/tked.md states the
// problem as solved, its gradient and the defaults.
#ifndef SIMCORE_SRC_TKED_PROBLEM_H_
#define SIMCORE_SRC_TKED_PROBLEM_H_

#include <Eigen/Dense>
#include <algorithm>
#include <span>
#include <vector>

#include "simcore/params.h"
#include "step_view.h"

namespace simcore {

// The optimisation problem of one step for one group of ICVs. Decision vector
// z: `blocks` move-blocked desired accelerations [m/s^2] per ICV, ICV-major
// (z[r * blocks + b] = block b of the group's r-th ICV). The prediction of eq.
// (13) over the horizon is affine in z while speeds stay positive: the speed of
// ICV r at predicted step j is v_free(j) + (S z_r)(j), S = the step response of
// the blocks (H x blocks, built once from dt, tau, H). Speeds are clipped at 0
// and the positions integrate the clipped speeds, so that a predicted stop is a
// stop; the lead is predicted at its current acceleration, and so are the HVs
// under tked.hv_prediction = open_loop. Under hv_model each HV neighbour
// follows eq. (1) with the population-mean sensitivity from an onset step
// fixed by Build (its reaction clock plus the mean reaction time; a clock not
// yet started starts when the previous plan turns its predecessor's lights
// on), then eq. (13); the HV behind a run depends on the plan through its
// predecessor's speed, and the gradient runs back through its recurrence.
class TkedProblem {
 public:
  explicit TkedProblem(const Params& params);

  int horizon_steps() const { return horizon_; }
  int blocks() const { return blocks_; }
  // First predicted step of block b (block b covers [block_start(b),
  // block_start(b+1))).
  int block_start(int b) const { return block_start_[b]; }
  // H x blocks: d v(j) / d z_b for j = 1..H (row j - 1), from eq. (13).
  const Eigen::MatrixXd& speed_response() const { return speed_response_; }

  // Sets up the problem of step `view` for the ICVs `group` (0-based car
  // indices, ascending): the pairs (g - 1, g) and (g, g + 1) of every g in the
  // group, each once. Cars outside the group are predicted open loop, so a
  // group that is not adjacent to another ICV of the step is independent of it.
  // `previous_plan` (dimension() values, optional): the warm start, which
  // fixes the predicted onset of an HV whose predecessor's lights are not yet
  // on (hv_model only).
  void Build(const StepView& view, std::span<const int> group,
             const double* previous_plan = nullptr);

  // The smallest diagonal entry of the regularization's Hessian, 2 rho
  // min_b n_b: a lower bound of every eigenvalue of the cost's Hessian
  // where the danger's part is positive semidefinite.
  double min_regularization_curvature() const {
    int shortest = horizon_;
    for (int b = 0; b < blocks_; ++b)
      shortest = std::min(shortest, block_start_[b + 1] - block_start_[b]);
    return 2.0 * params_.tked.regularization * shortest;
  }

  int dimension() const { return static_cast<int>(group_.size()) * blocks_; }
  // Bounds of z: [-D_i, a_max] for every block of ICV i.
  void Bounds(std::vector<double>* lower, std::vector<double>* upper) const;

  // Sum over the predicted steps j = 1..H and the pairs of
  // F = m_f / (2 max(s, s_min)) (v_f - v_p)^2 (v_f > v_p, else 0) [J/m], plus
  // regularization * sum over steps of a_des^2. With `grad` (size dimension()),
  // writes the exact gradient (almost everywhere: the cost has kinks where a
  // predicted speed reaches 0 and where a gap crosses s_min).
  double Cost(const double* z, double* grad) const;
  // Cost, gradient and Hessian (dimension() x dimension(), column-major,
  // written whole) from one forward pass: each danger term is the perspective
  // function F = m_f dv^2 / (2 max(s, s_min)) of the closing speed and the
  // gap, whose Hessian in (dv, s) is (m_f / s) [1, -dv/s]^T [1, -dv/s]; dv
  // and s are affine in z between the kinks (through the ICVs' speeds and
  // positions, and the HV behind the run's response to the last ICV), so the
  // Hessian is exact there. Plus the regularization's 2 rho n_b on the
  // diagonal. Positive semidefinite, and
  // definite when rho > 0; block tridiagonal (blocks x blocks per ICV: a pair
  // couples two adjacent ICVs at most). Storage is kept between calls (no
  // allocation once the largest dimension has been seen). Defined, with
  // GaussNewtonHessian, in tked_newton.cc.
  double CostGradientHessian(const double* z, double* grad,
                             double* hessian) const;
  // The same Hessian at the plan of the last Cost call (its forward pass is
  // what it reads), without evaluating the cost again.
  void GaussNewtonHessian(double* hessian) const;
  // The same, the lower band of half-bandwidth 2 blocks - 1 only (column j,
  // rows j..j + 2 blocks - 1; the rest of the array untouched): what the
  // solver's banded Cholesky reads.
  void BandHessian(double* hessian) const;
  // True when no pair is predicted to close under the zero plan z = 0: then
  // the danger is 0 there, and z = 0 is the exact minimizer (the cost is >= 0
  // and 0 at z = 0).
  bool ZeroPlanIsOptimal() const;

  // The predicted speeds v(j), j = 0..H, of `car` (a car of the last Build)
  // under plan z.
  std::vector<double> PredictedSpeeds(const double* z, int car) const;
  // The predicted step (0..H, or H + 1 for none) from which an HV column
  // follows eq. (1); -1 for a column predicted open loop.
  int PredictedOnset(int car) const;

 private:
  struct Pair {
    int pred;             // column of the predecessor in the trajectory tables
    int follower;         // column of the follower
    double half_mass_kg;  // m_f / 2
    double pred_length_m;
  };

  int Column(int car) const;
  // Eq. (1) after `onset`, then eq. (13), for HV column c, its predecessor's
  // speeds `vp` (rows 0..H) and speed one step before now `vp_prev`; writes
  // speed, position and the gates of the clamp and the stop into the tables.
  void BuildHvColumns(const StepView& view, const double* previous_plan);
  struct HvColumn;
  void PredictHv(const HvColumn& col, const double* vp, double vp_prev,
                 double* speed, double* pos) const;
  // The cost's gradient through HV column col's recurrence into its
  // predecessor's column (grad_v_ of both).
  void BackpropHv(const HvColumn& col) const;

  // GaussNewtonHessian for `blocks` (an int, or std::integral_constant for
  // the default 4).
  template <typename Blocks>
  void GaussNewtonHessianBody(double* hessian, Blocks blocks) const;

  // An HV column under hv_model.
  struct HvColumn {
    int column;
    int pred_column;     // < m: an ICV of the group (plan-dependent); else -1
    int onset;           // predicted step from which eq. (1) acts
    double v_prev;       // its speed one step before now
    double pred_v_prev;  // its predecessor's
    double max_decel;    // D of the car
  };
  std::vector<HvColumn> hv_columns_;
  double hv_alpha_ = 0.85;  // population-mean sensitivity
  int hv_delay_ = 11;       // steps of the population-mean reaction time
  // Fixed by the parameters.
  const Params& params_;
  int horizon_ = 1;
  int blocks_ = 1;
  double dt_ = 0.1;
  std::vector<int> block_start_;    // size blocks + 1
  Eigen::MatrixXd speed_response_;  // H x blocks
  Eigen::VectorXd
      free_accel_sum_;  // dt * sum_{i<j} c^i, j = 1..H (free v per a0)

  // Set by Build. Columns 0..m-1 are the group's ICVs, then their open-loop
  // neighbours. Rows 0..H: predicted steps (row 0 = now).
  std::vector<int> group_;
  std::vector<int> cars_;  // car index of each column
  std::vector<Pair> pairs_;
  std::vector<double> max_decel_;  // per ICV of the group
  Eigen::MatrixXd
      free_speed_;  // (H + 1) x m: the ICVs' speeds for z = 0, unclipped
  Eigen::MatrixXd
      fixed_speed_;            // (H + 1) x cols, clipped (ICV columns: scratch)
  Eigen::MatrixXd fixed_pos_;  // (H + 1) x cols (ICV columns: scratch)
  // Scratch of Cost (mutable: Cost is logically const).
  mutable Eigen::MatrixXd speed_, pos_, grad_v_, grad_x_;  // (H + 1) x cols
  mutable Eigen::MatrixXd lin_speed_, grad_lin_;           // H x m
  // (H + 1) x cols: HV columns' accelerations and the gates (1 where the
  // clamp of eq. (1) / the stop passes the derivative).
  mutable Eigen::MatrixXd hv_acc_, hv_gate_u_, hv_gate_v_;
  mutable std::vector<double> adj_v_, adj_x_, adj_a_;  // H + 1
  std::vector<double> hv_pred_speed_;                  // Build's scratch: H + 1
  // Scratch of CostGradientHessian: per ICV r and predicted step j = 1..H,
  // d v_r(j) / d z_r and d x_r(j) / d z_r (blocks values each, through the
  // stop's clip).
  mutable std::vector<double> gn_dv_, gn_dx_;
  // The same for a car that does not stop (S, and dt times its running sum),
  // and per ICV the tables in use.
  mutable std::vector<double> gn_free_dv_, gn_free_dx_;
  // Per step 0..H: the number of leading blocks with a nonzero entry in
  // those tables (the others are 0 at that step).
  mutable std::vector<int> gn_active_;
  mutable std::vector<const double*> gn_row_dv_, gn_row_dx_;
  // d v_h(j) / d z and d x_h(j) / d z of the HV behind the run (hv_model).
  mutable std::vector<double> gn_hv_dv_, gn_hv_dx_;
  // Per pair: the sums over the steps of its three blocks (3 blocks^2).
  mutable std::vector<double> gn_acc_;
};

}  // namespace simcore

#endif  // SIMCORE_SRC_TKED_PROBLEM_H_
