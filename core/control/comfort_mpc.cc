#include "core/control/comfort_mpc.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/common/units.h"
#include "core/solvers/dense_qp.h"

namespace heatmpc {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kViolationReportK = 1e-6;

// Squared distance from r to the interval [lo, hi].
double DistanceSquared(double r, double lo, double hi) {
  const double d = r < lo ? lo - r : (r > hi ? r - hi : 0.0);
  return d * d;
}

// Subtrees with fewer than 2^kUnboundedLevels leaves are enumerated without bounds.
constexpr int kUnboundedLevels = 5;

// Valve states in the search tree.
constexpr int8_t kFree = -1, kClosed = 0, kOpen = 1;

}  // namespace

// ---------------------------------------------------------------------------------------
// Internals shared by Solve and SolveForValves: one instance per solve. Everything that does
// not depend on the valve vector (per-room columns of the open-valve dynamics, their sign
// splits for the interval bound, the disturbance terms) is computed once here, so a leaf
// only assembles columns and a bound only adds per-column vectors.
class ComfortSolveContext {
 public:
  ComfortSolveContext(const ComfortMpc& mpc, const ComfortMpcInputs& in)
      : mpc_(mpc), in_(in), m_(mpc.model()), n_(m_.room_count()), hp_(mpc.horizon_steps()) {
    c_ = m_.water_specific_heat_j_per_kg_k();
    k_ = c_ * m_.nominal_flow_kg_per_s().cwiseProduct(m_.floor_bias());
    disturbance_term_.resize(2 * n_, hp_);
    for (int l = 0; l < hp_; ++l) disturbance_term_.col(l) = mpc.KnownStepTermK(in, l);
    heat_flow_ = m_.nominal_flow_kg_per_s().cwiseProduct(mpc.heat_flow_weight());
    heat_return_ = mpc.heat_return_factor();
    // The profile's range (ComfortMpcInputs::supply_lower_k) inside the pump's.
    t_min_ = mpc.supply_min_k();
    t_max_ = mpc.supply_max_k();
    if (in.supply_lower_k > 0.0 || in.supply_upper_k > 0.0) {
      t_min_ = std::clamp(in.supply_lower_k, mpc.supply_min_k(), mpc.supply_max_k());
      t_max_ = std::clamp(in.supply_upper_k, t_min_, mpc.supply_max_k());
    }
    first_lower_ = std::clamp(in.min_first_supply_k - t_min_, 0.0, t_max_ - t_min_);
    first_upper_ = t_max_ - t_min_;
    // Open valve j (eq. 8.22/8.25 with z = v T exact): P_j = k_j (T_out - T_f,j) enters
    // through B_d(:, j), so floor column j of the state matrix becomes A_d(:, j) - B_d(:, j)
    // k_j and T_out enters through B_d(:, j) k_j.
    supply_column_ = m_.b_d() * k_.asDiagonal();
    open_floor_column_ = m_.a_d().leftCols(n_) - supply_column_;
    a_plus_ = m_.a_d().cwiseMax(0.0);
    a_minus_ = m_.a_d().cwiseMin(0.0);
    open_plus_ = open_floor_column_.cwiseMax(0.0);
    open_minus_ = open_floor_column_.cwiseMin(0.0);
    next_lifted_.resize(2 * n_, hp_ + 1);
    previous_active_.assign(hp_, 0);
    supply_plus_ = supply_column_.cwiseMax(0.0);
    supply_minus_ = supply_column_.cwiseMin(0.0);
  }

  struct Leaf {
    // ok: the QP was solved to KKT optimality, or proven infeasible (objective = inf).
    bool ok = false;
    double objective = kInf;
    Eigen::VectorXd supply_k;  // Hp; empty when infeasible or failed
  };

  // The fixed-valve QP in y = [t; s], t_l = T_out,l - T_out,min, solved exactly.
  //
  // Two stages, both exact. (1) The QP in t alone with the floor rows dropped (so s = 0,
  // since s only costs and s >= 0): a relaxation of the full QP. If its optimum keeps every
  // floor in its band, it is feasible for the full QP with s = 0 and hence optimal there.
  // (2) Otherwise the full QP with slacks, started from stage 1's point. Near normal
  // operation floors stay in 19-29 C over one hour, so almost every leaf ends after (1),
  // a 4-variable QP with Hp rows (P_h,l >= 0).
  Leaf SolveLeaf(const std::vector<int8_t>& valves, const Eigen::VectorXd& warm_supply_k) {
    ++qps_solved_;
    const ComfortWeights& w = mpc_.weights();
    const double t_min = t_min_, width_k = t_max_ - t_min;
    const Eigen::VectorXd& q = heat_flow_;
    const Eigen::VectorXd& a_ret = heat_return_;

    // Dynamics for these valves: x_{l+1} = A_v x_l + b_v T_out,l + E_d d_l.
    state_matrix_ = m_.a_d();
    Eigen::VectorXd supply_gain = Eigen::VectorXd::Zero(2 * n_);  // b_v
    Eigen::VectorXd flow_return = Eigen::VectorXd::Zero(n_);      // q_i w_i r_i v_i
    double flow_total = 0.0;                                      // sum_i q_i w_i v_i
    for (int i = 0; i < n_; ++i) {
      if (valves[i] != kOpen) continue;
      state_matrix_.col(i) = open_floor_column_.col(i);
      supply_gain += supply_column_.col(i);
      flow_return(i) = q(i) * a_ret(i);
      flow_total += q(i);
    }

    // Condensed objective 1/2 t^T H t + g^T t + constant and rows, built by propagating the
    // lifted state x_l = xc + xg t (eq. 8.36 with z substituted).
    Eigen::MatrixXd& hessian = reduced_.hessian;
    Eigen::VectorXd& gradient = reduced_.gradient;
    Eigen::MatrixXd& heat_rows = reduced_.inequality;  // P_h,l >= 0 as -P_h,l(t) <= 0, kW
    Eigen::VectorXd& heat_bound = reduced_.inequality_bound;
    hessian.setZero(hp_, hp_);
    gradient.setZero(hp_);
    heat_rows.setZero(hp_, hp_);
    heat_bound.resize(hp_);
    double constant = 0.0;
    floor_gain_.resize(n_ * hp_, hp_);  // T_f,l+1 = floor_const_ + floor_gain_ t, stacked
    floor_const_.resize(n_ * hp_);
    // Lifted state [xc, xg]: column 0 the constant part, column 1 + j the gain on t_j; only
    // the first l + 1 columns are nonzero before step l.
    lifted_.setZero(2 * n_, hp_ + 1);
    lifted_.col(0) = in_.state_k;
    for (int l = 0; l < hp_; ++l) {
      const bool terminal = l == hp_ - 1;
      // P_h,l = c sum_i q_i w_i v_i (T_out,l - r_i T_f,l,i) (eq. 3.17 or eq. 8.27 / 3.34).
      ph_row_.noalias() = -c_ * (flow_return.transpose() * lifted_.topRows(n_));
      const double ph_c = ph_row_(0) + c_ * flow_total * t_min;
      ph_row_(1 + l) += c_ * flow_total;
      const auto ph_g = ph_row_.tail(hp_);
      const double heat_weight = w.heat_per_w2 + (terminal ? w.terminal_heat_per_w2 : 0.0);
      const double heat_error = ph_c - in_.heat_budget_w(l);
      hessian.noalias() += (2.0 * heat_weight) * ph_g.transpose() * ph_g;
      gradient.noalias() += (2.0 * heat_weight * heat_error) * ph_g.transpose();
      constant += heat_weight * heat_error * heat_error;
      // P_h,l >= P_min (the compressor's least output; 0 without one).
      heat_rows.row(l) = -1e-3 * ph_g;
      heat_bound(l) = 1e-3 * (ph_c - in_.min_heat_w);
      // R T_out,l^2 with T_out,l = t_min + t_l.
      hessian(l, l) += 2.0 * w.supply_per_k2;
      gradient(l) += 2.0 * w.supply_per_k2 * t_min;
      constant += w.supply_per_k2 * t_min * t_min;
      // Step: x_{l+1} = A_v x_l + b_v (t_min + t_l) + E_d d_l.
      for (int col = 0; col <= l; ++col) {
        next_lifted_.col(col).noalias() = state_matrix_ * lifted_.col(col);
      }
      lifted_.leftCols(l + 1) = next_lifted_.leftCols(l + 1);
      lifted_.col(0) += supply_gain * t_min + disturbance_term_.col(l);
      lifted_.col(1 + l) = supply_gain;
      // Room errors after the step (terminal one weighted by S, eq. 8.59).
      const double room_weight = w.room_per_k2 + (terminal ? w.terminal_room_per_k2 : 0.0);
      const auto room_gain = lifted_.bottomRightCorner(n_, hp_);
      if (in_.room_reference_per_step_k.size() == 0) {
        room_error_ = lifted_.col(0).tail(n_) - in_.room_reference_k;
      } else {
        room_error_ = lifted_.col(0).tail(n_) - in_.room_reference_per_step_k.col(l);
      }
      hessian.noalias() += (2.0 * room_weight) * room_gain.transpose().lazyProduct(room_gain);
      gradient.noalias() += (2.0 * room_weight) * room_gain.transpose() * room_error_;
      constant += room_weight * room_error_.squaredNorm();
      floor_gain_.middleRows(l * n_, n_) = lifted_.topRightCorner(n_, hp_);
      floor_const_.segment(l * n_, n_) = lifted_.col(0).head(n_);
    }

    Leaf leaf;
    // Stage 1 start: the warm supply temperatures if they keep P_h >= 0, else the greedy
    // lowest ones (FeasibleHeatStart).
    Eigen::VectorXd t0 = (warm_supply_k.array() - t_min).cwiseMax(0.0).cwiseMin(width_k).matrix();
    t0(0) = std::clamp(t0(0), first_lower_, first_upper_);
    // Warm start on the previous leaf's active set: put the rows P_h,l >= 0 that were
    // active there on their boundary (each t_l in turn, P_h,l depends on t_0..t_l only), so
    // the QP starts with them in its working set.
    Eigen::VectorXd on_active = t0;
    for (int l = 0; l < hp_; ++l) {
      if (!previous_active_[l] || !(heat_rows(l, l) < 0.0)) continue;
      const double rest = heat_bound(l) - heat_rows.row(l).head(l).dot(on_active.head(l));
      const double t_l = rest / heat_rows(l, l);
      if (t_l >= (l == 0 ? first_lower_ : 0.0) && t_l <= (l == 0 ? first_upper_ : width_k)) {
        on_active(l) = t_l;
      }
    }
    if (RowsHold(heat_rows, heat_bound, on_active)) t0 = on_active;
    if (!RowsHold(heat_rows, heat_bound, t0)) {
      bool proven_infeasible = false;
      if (!FeasibleHeatStart(heat_rows, heat_bound, first_lower_, first_upper_, width_k, &t0,
                             &proven_infeasible)) {
        leaf.ok = proven_infeasible;
        return leaf;
      }
    }
    reduced_.lower.setZero(hp_);
    reduced_.lower(0) = first_lower_;
    reduced_.upper.setConstant(hp_, width_k);
    reduced_.upper(0) = first_upper_;
    DenseQpOptions warm;
    warm.start_with_active_rows = true;
    const DenseQpResult stage1 = SolveDenseQp(reduced_, t0, warm);
    if (stage1.status == DenseQpStatus::kOptimal) {
      for (int l = 0; l < hp_; ++l) previous_active_[l] = stage1.inequality_multiplier(l) > 0.0;
    }
    if (stage1.status != DenseQpStatus::kOptimal &&
        stage1.status != DenseQpStatus::kMaxIterations) {
      return leaf;
    }
    const Eigen::VectorXd floors = floor_const_ + floor_gain_ * stage1.x;
    // Tolerance: a violation d would cost about floor_per_k * d; 1e-11 K keeps that far
    // below the 1e-6 relative agreement we promise.
    if (stage1.status == DenseQpStatus::kOptimal &&
        floors.maxCoeff() <= mpc_.floor_max_k() + kFloorCheckK &&
        floors.minCoeff() >= mpc_.floor_min_k() - kFloorCheckK) {
      leaf.ok = true;
      leaf.objective = stage1.objective + constant;
      leaf.supply_k = stage1.x.array() + t_min;
      return leaf;
    }

    // Stage 2: the full QP in y = [t; s] with the softened floor rows of eq. 8.32:
    //   T_f,l,i - s_i <= T_f,max + eps,  -T_f,l,i - s_i <= -(T_f,min - eps),  and P_h >= 0.
    ++full_qps_;
    const int nv = hp_ + n_, floor_rows = 2 * n_ * hp_;
    DenseQp qp;
    qp.hessian = Eigen::MatrixXd::Zero(nv, nv);
    qp.hessian.topLeftCorner(hp_, hp_) = hessian;
    qp.gradient = Eigen::VectorXd::Zero(nv);
    qp.gradient.head(hp_) = gradient;
    for (int i = 0; i < n_; ++i) {
      qp.hessian(hp_ + i, hp_ + i) = 2.0 * w.floor_per_k2;
      qp.gradient(hp_ + i) = w.floor_per_k;
    }
    qp.inequality = Eigen::MatrixXd::Zero(floor_rows + hp_, nv);
    qp.inequality_bound.resize(floor_rows + hp_);
    for (int r = 0; r < n_ * hp_; ++r) {
      const int i = r % n_;
      qp.inequality.block(2 * r, 0, 1, hp_) = floor_gain_.row(r);
      qp.inequality(2 * r, hp_ + i) = -1.0;
      qp.inequality_bound(2 * r) = mpc_.floor_max_k() - floor_const_(r);
      qp.inequality.block(2 * r + 1, 0, 1, hp_) = -floor_gain_.row(r);
      qp.inequality(2 * r + 1, hp_ + i) = -1.0;
      qp.inequality_bound(2 * r + 1) = floor_const_(r) - mpc_.floor_min_k();
    }
    qp.inequality.bottomLeftCorner(hp_, hp_) = heat_rows;
    qp.inequality_bound.tail(hp_) = heat_bound;
    qp.lower = Eigen::VectorXd::Zero(nv);
    qp.lower(0) = first_lower_;
    qp.upper = Eigen::VectorXd::Constant(nv, kInf);
    qp.upper.head(hp_).setConstant(width_k);
    qp.upper(0) = first_upper_;
    // Feasible start: stage 1's supply temperatures (they keep P_h >= 0), slacks at the
    // floors' violations.
    Eigen::VectorXd y0 = Eigen::VectorXd::Zero(nv);
    y0.head(hp_) = stage1.x;
    for (int r = 0; r < n_ * hp_; ++r) {
      const int i = r % n_;
      y0(hp_ + i) =
          std::max({y0(hp_ + i), floors(r) - mpc_.floor_max_k(), mpc_.floor_min_k() - floors(r)});
    }
    const DenseQpResult solved = SolveDenseQp(qp, y0);
    if (solved.status != DenseQpStatus::kOptimal &&
        solved.status != DenseQpStatus::kMaxIterations) {
      return leaf;
    }
    leaf.ok = solved.status == DenseQpStatus::kOptimal;
    leaf.objective = solved.objective + constant;
    leaf.supply_k = solved.x.head(hp_).array() + t_min;
    return leaf;
  }

  // A lower bound for pruning against `incumbent`: every valve vector below the node (it
  // agrees with `valves` where they are not kFree) and every feasible supply trajectory
  // has V >= min(incumbent, returned value); +inf when no such point can beat the incumbent.
  //
  // Proof. (1) Supply range (optimality-based tightening). Only points with V < incumbent
  // matter. Every term of V is >= 0, so such a point has heat_weight_l (P_h,l - B_l)^2 <
  // incumbent, i.e. P_h,l in [B_l - d_l, B_l + d_l], d_l = sqrt(incumbent / heat_weight_l),
  // and P_h,l >= 0 (hard). If some valve is open, with O the open set and Q_O = sum_O q_j,
  //   T_out,l = P_h,l / (c Q_O) + sum_O q_j a_j T_f,l,j / Q_O,
  // the second part being a weighted mean of a_j T_f,l,j over O. So T_out,l lies in
  //   [P_lo / (c Q_max) + min_j a_j T_f^lo,  P_hi / (c Q_min) + max_j a_j T_f^hi]
  // (j over the valves that may be open, Q_max their total flow, Q_min the least flow of a
  // nonempty open set, a_j > 0, T_f enclosed as below), intersected with the pump's range.
  // If no valve is open, T_out,l has no effect on the states or P_h = 0, so the open-valve
  // terms below, the only ones using T_out,l, may assume the tightened range.
  // (2) Interval arithmetic encloses each predicted quantity (T_r,l,i, P_h,l, T_f,l,i) over
  // the whole set: for one valve column the map (v_j, T_f,j, T_out) -> A_d(:,j) T_f,j +
  // v_j B_d(:,j) k_j (T_out - T_f,j) is affine in (T_f,j, T_out) for each v_j, so its range
  // over a box is the sum of the ranges of its terms (positive and negative parts of the
  // coefficients, precomputed in the constructor), and the hull over v_j in {0, 1} (or the
  // one allowed value) encloses both; summing columns and E_d d_l encloses x_{l+1}
  // (dropping correlations only widens intervals). The P_h enclosure is cut to [P_lo,
  // P_hi]; empty means no point beats the incumbent. (3) Each term of V is at least its
  // minimum over its enclosing interval (a squared distance to the reference), and a sum
  // of lower bounds bounds the sum. Nothing here assumes signs of A_d or B_d.
  double LowerBound(const std::vector<int8_t>& valves, double incumbent) {
    const ComfortWeights& w = mpc_.weights();
    const double t_min = t_min_, t_max = t_max_;
    const Eigen::VectorXd& q = heat_flow_;
    const Eigen::VectorXd& a_ret = heat_return_;
    double flow_fixed = 0.0, flow_max = 0.0, flow_free_min = kInf;
    bool any_open = false, any_free = false;
    for (int j = 0; j < n_; ++j) {
      if (valves[j] == kClosed) continue;
      flow_max += q(j);
      if (valves[j] == kOpen) {
        flow_fixed += q(j);
        any_open = true;
      } else {
        flow_free_min = std::min(flow_free_min, q(j));
        any_free = true;
      }
    }
    const double flow_min = any_open ? flow_fixed : flow_free_min;
    lo_ = in_.state_k;
    hi_ = in_.state_k;
    slack_.setZero(n_);
    double bound = 0.0;
    for (int l = 0; l < hp_; ++l) {
      const double heat_weight = w.heat_per_w2 + (l == hp_ - 1 ? w.terminal_heat_per_w2 : 0.0);
      const double reach_w = std::isfinite(incumbent) ? std::sqrt(incumbent / heat_weight) : kInf;
      const double p_lo = std::max(in_.min_heat_w, in_.heat_budget_w(l) - reach_w);
      const double p_hi = in_.heat_budget_w(l) + reach_w;
      if (p_hi < -kHeatInfeasibleW) return kInf;
      // (1) Supply range for this step (step 0 has the ramp-down bound).
      const double t_floor = l == 0 ? t_min + first_lower_ : t_min;
      double t_lo = t_floor, t_hi = t_max;
      if (any_open || any_free) {
        double mean_lo = kInf, mean_hi = -kInf;
        for (int j = 0; j < n_; ++j) {
          if (valves[j] == kClosed) continue;
          mean_lo = std::min(mean_lo, a_ret(j) * lo_(j));
          mean_hi = std::max(mean_hi, a_ret(j) * hi_(j));
        }
        t_lo = std::max(t_floor, p_lo / (c_ * flow_max) + mean_lo);
        t_hi = std::min(t_max, p_hi / (c_ * flow_min) + mean_hi);
        if (t_lo > t_hi) {
          // No open set reaches the heat window: only the all-closed leaf is left, if it
          // is below this node (P_h = 0 there).
          if (any_open || p_lo > 0.0) return kInf;
          t_lo = t_floor;
          t_hi = t_max;
        }
      }
      // The supply penalty R T_out^2; T_out >= t_lo > 0 K when a valve is open and >= t_min
      // always.
      bound += w.supply_per_k2 * (any_open ? t_lo * t_lo : t_floor * t_floor);
      // (2) P_h,l enclosure.
      double ph_lo = 0.0, ph_hi = 0.0;
      for (int j = 0; j < n_; ++j) {
        if (valves[j] == kClosed) continue;
        const double cq = c_ * q(j), a = a_ret(j);  // a_j > 0
        double open_lo = cq * (t_lo - a * hi_(j));
        double open_hi = cq * (t_hi - a * lo_(j));
        if (valves[j] == kFree) {
          open_lo = std::min(open_lo, 0.0);
          open_hi = std::max(open_hi, 0.0);
        }
        ph_lo += open_lo;
        ph_hi += open_hi;
      }
      ph_lo = std::max(ph_lo, p_lo);
      ph_hi = std::min(ph_hi, p_hi);
      if (ph_lo > ph_hi + kHeatInfeasibleW) return kInf;
      bound += heat_weight * DistanceSquared(in_.heat_budget_w(l), ph_lo, ph_hi);
      // State enclosure: room columns, then floor columns with their valve.
      next_lo_.noalias() = a_plus_.rightCols(n_) * lo_.tail(n_);
      next_lo_.noalias() += a_minus_.rightCols(n_) * hi_.tail(n_);
      next_lo_ += disturbance_term_.col(l);
      next_hi_.noalias() = a_plus_.rightCols(n_) * hi_.tail(n_);
      next_hi_.noalias() += a_minus_.rightCols(n_) * lo_.tail(n_);
      next_hi_ += disturbance_term_.col(l);
      for (int j = 0; j < n_; ++j) {
        const double f_lo = lo_(j), f_hi = hi_(j);
        if (valves[j] == kClosed) {
          next_lo_ += a_plus_.col(j) * f_lo + a_minus_.col(j) * f_hi;
          next_hi_ += a_plus_.col(j) * f_hi + a_minus_.col(j) * f_lo;
          continue;
        }
        supply_lo_ = supply_plus_.col(j) * t_lo + supply_minus_.col(j) * t_hi;
        supply_hi_ = supply_plus_.col(j) * t_hi + supply_minus_.col(j) * t_lo;
        if (valves[j] == kOpen) {
          next_lo_ += open_plus_.col(j) * f_lo + open_minus_.col(j) * f_hi + supply_lo_;
          next_hi_ += open_plus_.col(j) * f_hi + open_minus_.col(j) * f_lo + supply_hi_;
        } else {
          column_lo_ =
              (a_plus_.col(j) * f_lo + a_minus_.col(j) * f_hi)
                  .cwiseMin(open_plus_.col(j) * f_lo + open_minus_.col(j) * f_hi + supply_lo_);
          column_hi_ =
              (a_plus_.col(j) * f_hi + a_minus_.col(j) * f_lo)
                  .cwiseMax(open_plus_.col(j) * f_hi + open_minus_.col(j) * f_lo + supply_hi_);
          next_lo_ += column_lo_;
          next_hi_ += column_hi_;
        }
      }
      lo_.swap(next_lo_);
      hi_.swap(next_hi_);
      const bool terminal = l == hp_ - 1;
      const double room_weight = w.room_per_k2 + (terminal ? w.terminal_room_per_k2 : 0.0);
      for (int i = 0; i < n_; ++i) {
        bound += room_weight * DistanceSquared(in_.RoomReferenceK(i, l), lo_(n_ + i), hi_(n_ + i));
        slack_(i) = std::max({slack_(i), lo_(i) - mpc_.floor_max_k(), mpc_.floor_min_k() - hi_(i)});
      }
    }
    for (int i = 0; i < n_; ++i)
      bound += w.floor_per_k * slack_(i) + w.floor_per_k2 * slack_(i) * slack_(i);
    return bound;
  }

  int64_t qps_solved() const { return qps_solved_; }
  int64_t full_qps() const { return full_qps_; }

 private:
  static constexpr double kFloorCheckK = 1e-11;
  // An enclosure of P_h below -1 mW is infeasible beyond rounding.
  static constexpr double kHeatInfeasibleW = 1e-3;

  // Whether G t <= h within the QP solver's own start tolerance.
  static bool RowsHold(const Eigen::MatrixXd& g, const Eigen::VectorXd& h,
                       const Eigen::VectorXd& t) {
    const Eigen::VectorXd residual = g * t - h;
    for (int r = 0; r < residual.size(); ++r) {
      if (residual(r) > 1e-10 * (1.0 + std::abs(h(r)))) return false;
    }
    return true;
  }

  // A start with P_h,l >= 0 for every l. P_h,l depends on t_0..t_l only, with coefficient
  // c sum q v > 0 on t_l, so choosing each t_l as the lowest value that keeps P_h,l >= 0
  // (given the earlier ones) finds a point whenever one exists provided the coefficients on
  // earlier t_j are <= 0 (a warmer past supply warms the floors and lowers the later P_h,
  // which holds for A_d, B_d >= 0): then every feasible t' has t'_j >= t_j by induction,
  // so if t_l must exceed its range so must t'_l. Otherwise failure is not a proof.
  // t_0 also has the lower bound first_lower (the supply may not drop faster than the
  // compressor's stop hysteresis); raising t_0 only lowers later P_h in the monotone case,
  // so the argument still holds.
  static bool FeasibleHeatStart(const Eigen::MatrixXd& g, const Eigen::VectorXd& h,
                                double first_lower, double first_upper, double width_k,
                                Eigen::VectorXd* t, bool* proven_infeasible) {
    const int hp = static_cast<int>(h.size());
    bool monotone = true;
    t->setZero(hp);
    (*t)(0) = first_lower;
    for (int l = 0; l < hp; ++l) {
      double rest = h(l);  // g(l, l) t_l <= h(l) - sum_{j<l} g(l, j) t_j, g(l, l) < 0
      for (int j = 0; j < l; ++j) {
        rest -= g(l, j) * (*t)(j);
        monotone = monotone && g(l, j) >= 0.0;
      }
      if (!(g(l, l) < 0.0)) {
        // No open valve: P_h,l = 0 identically, the row reads 0 <= rest. Below zero beyond
        // rounding it cannot hold (a minimum heat with all valves closed).
        if (rest < -1e-10 * (1.0 + std::abs(h(l)))) {
          *proven_infeasible = rest < -1e-6;
          return false;
        }
        continue;
      }
      const double needed = rest / g(l, l);
      if (needed > (l == 0 ? first_upper : width_k)) {
        *proven_infeasible = monotone;
        return false;
      }
      (*t)(l) = std::max(l == 0 ? first_lower : 0.0, needed);
    }
    return RowsHold(g, h, *t);
  }

  const ComfortMpc& mpc_;
  const ComfortMpcInputs& in_;
  const MultiZoneModel& m_;
  const int n_, hp_;
  double c_ = 0.0;
  Eigen::VectorXd k_, heat_flow_, heat_return_;
  double t_min_ = 0.0, t_max_ = 0.0;  // the supply range of this solve, K
  double first_lower_ = 0.0;          // lower bound of t_0 = T_out,0 - T_out,min, K
  double first_upper_ = 0.0;          // upper bound of t_0, K (t_max_ - t_min_ unless pinned)

 public:
  // Fixes T_out,0 at supply_k (a discrete profile's choice) for the following leaves.
  void PinFirstSupply(double supply_k) {
    first_lower_ = first_upper_ = std::clamp(supply_k - t_min_, 0.0, t_max_ - t_min_);
  }

 private:
  Eigen::MatrixXd disturbance_term_, supply_column_, open_floor_column_;
  Eigen::MatrixXd a_plus_, a_minus_, open_plus_, open_minus_, supply_plus_, supply_minus_;
  // Scratch (reused between nodes to avoid allocations).
  Eigen::MatrixXd state_matrix_, floor_gain_;
  Eigen::VectorXd floor_const_, lo_, hi_, next_lo_, next_hi_, column_lo_, column_hi_, slack_,
      supply_lo_, supply_hi_, room_error_;
  Eigen::MatrixXd lifted_, next_lifted_;
  Eigen::RowVectorXd ph_row_;
  DenseQp reduced_;                    // stage 1 QP of the current leaf
  std::vector<char> previous_active_;  // P_h rows active at the previous stage 1 optimum
  int64_t qps_solved_ = 0, full_qps_ = 0;
};

// ---------------------------------------------------------------------------------------

StatusOr<ComfortMpc> ComfortMpc::Create(const HouseConfig& house) {
  StatusOr<MultiZoneModel> model = MultiZoneModel::Create(house, house.comfort_mpc.sample_time_s);
  if (!model.ok()) return model.status();
  return ComfortMpc(std::move(model).value(), house);
}

ComfortMpc::ComfortMpc(MultiZoneModel model, const HouseConfig& house)
    : model_(std::move(model)), config_(house.comfort_mpc) {
  const ComfortMpcConfig& c = config_;
  weights_.room_per_k2 = 1.0 / (c.room_error_scale_k * c.room_error_scale_k);
  weights_.heat_per_w2 = c.heat_weight_factor / (c.heat_error_scale_w * c.heat_error_scale_w);
  weights_.supply_per_k2 = 1.0 / (c.supply_temperature_scale_k * c.supply_temperature_scale_k);
  weights_.terminal_room_per_k2 = c.slack_weight * weights_.room_per_k2;
  weights_.terminal_heat_per_w2 = c.slack_weight / (c.heat_error_scale_w * c.heat_error_scale_w);
  weights_.floor_per_k = c.floor_violation_weight_per_k;
  weights_.floor_per_k2 = c.floor_violation_weight_per_k2;
  supply_min_k_ = KelvinFromCelsius(house.heat_pump.supply_temperature_min_c);
  supply_max_k_ = KelvinFromCelsius(house.heat_pump.supply_temperature_max_c);
  floor_min_k_ = KelvinFromCelsius(house.comfort.floor_temperature_min_c) - c.big_m_epsilon_k;
  floor_max_k_ = KelvinFromCelsius(house.comfort.floor_temperature_max_c) + c.big_m_epsilon_k;
  const int n = model_.room_count();
  if (c.heat_tracking == HeatTracking::kDeliveredToFloors) {
    heat_flow_weight_ = model_.floor_bias();
    heat_return_factor_ = Eigen::VectorXd::Ones(n);
  } else {
    heat_flow_weight_ = Eigen::VectorXd::Ones(n);
    heat_return_factor_ = model_.return_factor();
  }
}

double ComfortMpc::TrackedHeatW(const Eigen::VectorXd& x, const MultiZoneInput& u) const {
  const int n = model_.room_count();
  const double c = model_.water_specific_heat_j_per_kg_k();
  double p = 0.0;
  for (int i = 0; i < n; ++i) {
    p += c * u.flow_kg_per_s(i) * heat_flow_weight_(i) *
         (u.supply_temperature_k - heat_return_factor_(i) * x(i));
  }
  return p;
}

Eigen::VectorXd ComfortMpc::KnownStepTermK(const ComfortMpcInputs& in, int l) const {
  Eigen::VectorXd term = model_.e_d() * in.forecast[l].AsVector();
  if (in.room_heat_w.size() > 0) term.noalias() += model_.g_d() * in.room_heat_w;
  if (in.room_heat_per_step_w.size() > 0)
    term.noalias() += model_.g_d() * in.room_heat_per_step_w.col(l);
  return term;
}

FieldProblems ComfortMpc::ValidateInputs(const ComfortMpcInputs& in) const {
  FieldProblems problems;
  const int n = model_.room_count(), hp = horizon_steps();
  if (in.state_k.size() != 2 * n || !in.state_k.allFinite()) {
    problems.push_back({"state_k", "must hold " + std::to_string(2 * n) + " finite values"});
  }
  if (static_cast<int>(in.forecast.size()) < hp) {
    problems.push_back({"forecast", "must cover " + std::to_string(hp) + " steps"});
  } else {
    for (int l = 0; l < hp; ++l) {
      if (!in.forecast[l].AsVector().allFinite()) {
        problems.push_back({"forecast", "step " + std::to_string(l) + " is not finite"});
        break;
      }
    }
  }
  if (in.room_reference_k.size() != n || !in.room_reference_k.allFinite()) {
    problems.push_back({"room_reference_k", "must hold " + std::to_string(n) + " finite values"});
  }
  if (in.room_reference_per_step_k.size() != 0 &&
      (in.room_reference_per_step_k.rows() != n || in.room_reference_per_step_k.cols() != hp ||
       !in.room_reference_per_step_k.allFinite())) {
    problems.push_back({"room_reference_per_step_k", "must be empty or N x Hp finite values"});
  }
  if (in.heat_budget_w.size() != hp || !in.heat_budget_w.allFinite()) {
    problems.push_back({"heat_budget_w", "must hold " + std::to_string(hp) + " finite values"});
  }
  if (!in.valve_fixed.empty() && static_cast<int>(in.valve_fixed.size()) != n) {
    problems.push_back({"valve_fixed", "must be empty or hold " + std::to_string(n) + " entries"});
  }
  if (std::any_of(in.valve_fixed.begin(), in.valve_fixed.end(),
                  [](int8_t v) { return v < -1 || v > 1; })) {
    problems.push_back({"valve_fixed", "entries are -1, 0 or 1"});
  }
  if ((in.room_heat_w.size() != 0 && in.room_heat_w.size() != n) || !in.room_heat_w.allFinite()) {
    problems.push_back(
        {"room_heat_w", "must be empty or hold " + std::to_string(n) + " finite values"});
  }
  if (in.room_heat_per_step_w.size() != 0 &&
      (in.room_heat_per_step_w.rows() != n || in.room_heat_per_step_w.cols() < hp ||
       !in.room_heat_per_step_w.allFinite())) {
    problems.push_back({"room_heat_per_step_w", "must be empty or N x Hp finite values"});
  }
  if (!std::isfinite(in.min_heat_w) || in.min_heat_w < 0.0) {
    problems.push_back({"min_heat_w", "must be finite and >= 0"});
  }
  if (!std::isfinite(in.supply_lower_k) || !std::isfinite(in.supply_upper_k) ||
      in.supply_lower_k > in.supply_upper_k) {
    problems.push_back({"supply_lower_k, supply_upper_k", "must be finite, lower <= upper"});
  }
  for (size_t i = 0; i < in.first_supply_choices_k.size(); ++i) {
    if (!std::isfinite(in.first_supply_choices_k[i]) ||
        (i > 0 && in.first_supply_choices_k[i] < in.first_supply_choices_k[i - 1])) {
      problems.push_back({"first_supply_choices_k", "must be finite and sorted"});
      break;
    }
  }
  return problems;
}

ComfortMpcResult ComfortMpc::Evaluate(const ComfortMpcInputs& in,
                                      const std::vector<bool>& valves_open,
                                      const Eigen::VectorXd& supply_temperature_k) const {
  const int n = model_.room_count(), hp = horizon_steps();
  ComfortMpcResult r;
  r.valves_open = valves_open;
  r.supply_temperature_k = supply_temperature_k;
  r.predicted_room_temperature_k.resize(n, hp);
  r.predicted_floor_temperature_k.resize(n, hp);
  r.heat_power_w.resize(hp);
  r.floor_slack_k = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd flows = model_.FlowsForValves(valves_open);
  Eigen::VectorXd x = in.state_k;
  const ComfortWeights& w = weights_;
  for (int l = 0; l < hp; ++l) {
    const MultiZoneInput u{flows, supply_temperature_k(l)};
    r.heat_power_w(l) = TrackedHeatW(x, u);
    const double heat_error = r.heat_power_w(l) - in.heat_budget_w(l);
    r.cost.heat_tracking += w.heat_per_w2 * heat_error * heat_error;
    r.cost.supply_penalty += w.supply_per_k2 * u.supply_temperature_k * u.supply_temperature_k;
    x = model_.Step(x, u, in.forecast[l]);
    if (in.room_heat_w.size() > 0) x.noalias() += model_.g_d() * in.room_heat_w;
    if (in.room_heat_per_step_w.size() > 0) {
      x.noalias() += model_.g_d() * in.room_heat_per_step_w.col(l);
    }
    r.predicted_floor_temperature_k.col(l) = x.head(n);
    r.predicted_room_temperature_k.col(l) = x.tail(n);
    const Eigen::VectorXd room_error =
        in.room_reference_per_step_k.size() == 0
            ? Eigen::VectorXd(x.tail(n) - in.room_reference_k)
            : Eigen::VectorXd(x.tail(n) - in.room_reference_per_step_k.col(l));
    r.cost.room_tracking += w.room_per_k2 * room_error.squaredNorm();
    if (l == hp - 1) {
      r.cost.terminal_slack = w.terminal_room_per_k2 * room_error.squaredNorm() +
                              w.terminal_heat_per_w2 * heat_error * heat_error;
    }
  }
  for (int i = 0; i < n; ++i) {
    SoftConstraintViolation worst;
    for (int l = 0; l < hp; ++l) {
      const double tf = r.predicted_floor_temperature_k(i, l);
      const double above = tf - floor_max_k_, below = floor_min_k_ - tf;
      if (above > worst.amount_k) worst = {"floor_max", i, l + 1, above};
      if (below > worst.amount_k) worst = {"floor_min", i, l + 1, below};
    }
    r.floor_slack_k(i) = worst.amount_k;
    r.cost.floor_violation +=
        w.floor_per_k * worst.amount_k + w.floor_per_k2 * worst.amount_k * worst.amount_k;
    if (worst.amount_k > kViolationReportK) r.violations.push_back(worst);
  }
  r.cost.total = r.cost.room_tracking + r.cost.heat_tracking + r.cost.supply_penalty +
                 r.cost.terminal_slack + r.cost.floor_violation;
  return r;
}

StatusOr<ComfortMpcResult> ComfortMpc::SolveForValves(const ComfortMpcInputs& in,
                                                      const std::vector<bool>& valves_open) const {
  if (Status s = ProblemsStatus("comfort MPC inputs", ValidateInputs(in)); !s.ok()) return s;
  if (static_cast<int>(valves_open.size()) != model_.room_count()) {
    return InvalidArgument("valves_open must hold one entry per room");
  }
  const auto start = Clock::now();
  ComfortSolveContext context(*this, in);
  std::vector<int8_t> valves(valves_open.size());
  for (size_t i = 0; i < valves.size(); ++i) valves[i] = valves_open[i] ? kOpen : kClosed;
  const ComfortSolveContext::Leaf leaf = context.SolveLeaf(
      valves, Eigen::VectorXd::Constant(horizon_steps(), 0.5 * (supply_min_k_ + supply_max_k_)));
  if (leaf.supply_k.size() == 0) {
    return leaf.ok ? FailedPrecondition("no supply temperature keeps P_h >= 0 for these valves")
                   : Internal("fixed-valve QP failed");
  }
  ComfortMpcResult r = Evaluate(in, valves_open, leaf.supply_k);
  r.objective = leaf.objective;
  r.outcome = leaf.ok ? SolveOutcome::kOptimal : SolveOutcome::kNotConverged;
  r.nodes = 1;
  r.qps_solved = 1;
  r.solve_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return r;
}

namespace {

// The discrete profiles' T_out,0 (ComfortMpcInputs::first_supply_choices_k) for valves
// chosen with it free: the fixed-T_out,0 QP's optimal value is convex in T_out,0 (the
// partial minimum of a convex QP), so the best choice is one of the two around the free
// optimum; the others are tried only when neither is feasible. Returns the free leaf when
// no choice is (the comfort layer then plans the range's nearest point; the translation
// rounds it).
ComfortSolveContext::Leaf ChooseFirstSupply(ComfortSolveContext& context,
                                            const std::vector<double>& all_choices_k,
                                            double min_first_supply_k,
                                            const std::vector<int8_t>& valves,
                                            const ComfortSolveContext::Leaf& free,
                                            bool* all_leaves_exact) {
  // The supply ramp-down (ComfortMpcInputs::min_first_supply_k) holds for a pump on its own
  // curve too: a command far below the running supply stops its compressor at low load.
  // Only the members at or above it count; none: the highest.
  std::vector<double> choices_k;
  for (double c : all_choices_k) {
    if (c >= min_first_supply_k - 1e-9) choices_k.push_back(c);
  }
  if (choices_k.empty()) choices_k.push_back(all_choices_k.back());
  const double t0_k = free.supply_k(0);
  std::vector<size_t> around, rest;
  size_t above = 0;
  while (above < choices_k.size() && choices_k[above] < t0_k) ++above;
  if (above > 0) around.push_back(above - 1);
  if (above < choices_k.size()) around.push_back(above);
  for (size_t i = 0; i < choices_k.size(); ++i) {
    if (std::find(around.begin(), around.end(), i) == around.end()) rest.push_back(i);
  }
  ComfortSolveContext::Leaf best;
  for (const std::vector<size_t>* group : {&around, &rest}) {
    for (size_t i : *group) {
      context.PinFirstSupply(choices_k[i]);
      const ComfortSolveContext::Leaf leaf = context.SolveLeaf(valves, free.supply_k);
      *all_leaves_exact = *all_leaves_exact && leaf.ok;
      if (leaf.supply_k.size() > 0 && leaf.objective < best.objective) best = leaf;
    }
    if (best.supply_k.size() > 0) return best;
  }
  return free;
}

}  // namespace

StatusOr<ComfortMpcResult> ComfortMpc::Solve(const ComfortMpcInputs& in,
                                             const ComfortMpcOptions& options) const {
  if (Status s = ProblemsStatus("comfort MPC inputs", ValidateInputs(in)); !s.ok()) return s;
  const auto start = Clock::now();
  const double budget_ms =
      options.time_budget_ms > 0.0 ? options.time_budget_ms : config_.time_budget_ms;
  const int n = model_.room_count();
  ComfortSolveContext context(*this, in);

  // Branching order: the rooms whose valve matters most first (largest reference error),
  // so that interval bounds become decisive near the root.
  // Valves the house does not move (a valve that does not follow its command,
  // core/control/following.h) are fixed at the state they have; only the others branch.
  auto fixed = [&](int i) -> int8_t {
    return i < static_cast<int>(in.valve_fixed.size()) ? in.valve_fixed[i] : kFree;
  };
  std::vector<int> order;
  for (int i = 0; i < n; ++i) {
    if (fixed(i) == kFree) order.push_back(i);
  }
  const int n_free = static_cast<int>(order.size());
  const Eigen::VectorXd room_error = in.state_k.tail(n) - in.room_reference_k;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return std::abs(room_error(a)) > std::abs(room_error(b)); });

  // Incumbent: open the rooms below their reference (never empty: the search never
  // returns nothing, however short the budget). If P_h >= 0 cannot hold for it (only with
  // floors far above 29 C), all valves closed is always feasible (P_h = 0).
  std::vector<int8_t> best_valves(n);
  for (int i = 0; i < n; ++i) {
    best_valves[i] = fixed(i) != kFree ? fixed(i) : room_error(i) < 0.0 ? kOpen : kClosed;
  }
  const Eigen::VectorXd mid_supply_k =
      Eigen::VectorXd::Constant(horizon_steps(), 0.5 * (supply_min_k_ + supply_max_k_));
  ComfortSolveContext::Leaf best = context.SolveLeaf(best_valves, mid_supply_k);
  bool all_leaves_exact = best.ok;
  if (best.supply_k.size() == 0 && in.min_heat_w > 0.0) {
    // All valves open take the most heat at any supply temperature.
    for (int i = 0; i < n; ++i) best_valves[i] = fixed(i) != kFree ? fixed(i) : kOpen;
    best = context.SolveLeaf(best_valves, mid_supply_k);
    all_leaves_exact = all_leaves_exact && best.ok;
    if (best.supply_k.size() == 0) {
      // Not even every circuit takes the minimum output (floors near the supply limit):
      // solve without it and say so; the compressor may then stop at low load.
      ComfortMpcInputs relaxed = in;
      relaxed.min_heat_w = 0.0;
      StatusOr<ComfortMpcResult> r = Solve(relaxed, options);
      if (r.ok()) r->min_heat_relaxed = true;
      return r;
    }
  }
  if (best.supply_k.size() == 0) {
    for (int i = 0; i < n; ++i) best_valves[i] = fixed(i) != kFree ? fixed(i) : kClosed;
    best = context.SolveLeaf(best_valves, mid_supply_k);
    all_leaves_exact = all_leaves_exact && best.ok;
    if (best.supply_k.size() == 0) return Internal("fixed-valve QP failed");
  }

  int64_t nodes = 0;
  bool stopped = false, over_time = false;
  auto elapsed_ms = [&]() {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  };
  // Improve the incumbent by single valve flips until none helps: a good incumbent from the
  // start is what lets the bounds prune (each flip is one cheap QP). Heuristic only; the
  // search below is what proves optimality.
  if (!options.exhaustive) {
    for (bool improved = true; improved && !over_time;) {
      improved = false;
      for (int i : order) {
        if (over_time) break;
        std::vector<int8_t> flipped = best_valves;
        flipped[i] = flipped[i] == kOpen ? kClosed : kOpen;
        const ComfortSolveContext::Leaf leaf = context.SolveLeaf(flipped, best.supply_k);
        all_leaves_exact = all_leaves_exact && leaf.ok;
        if (leaf.supply_k.size() > 0 && leaf.objective < best.objective) {
          best = leaf;
          best_valves = flipped;
          improved = true;
        }
        over_time = elapsed_ms() > budget_ms;
      }
    }
    stopped = over_time;
  }
  std::vector<int8_t> valves(n, kFree);
  for (int i = 0; i < n; ++i) valves[i] = fixed(i);
  // Branching order by a one-level look-ahead: the rooms whose fixed valve raises the
  // bound of one child most go first, so whole subtrees are pruned near the root.
  if (!options.exhaustive && !stopped) {
    std::vector<double> score(n);
    for (int i : order) {
      valves[i] = kOpen;
      const double open_bound = context.LowerBound(valves, best.objective);
      valves[i] = kClosed;
      const double closed_bound = context.LowerBound(valves, best.objective);
      valves[i] = kFree;
      score[i] = std::max(open_bound, closed_bound);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[a] > score[b]; });
  }
  auto out_of_budget = [&]() {
    if (options.max_nodes > 0 && nodes >= options.max_nodes) return true;
    if ((nodes & 15) == 0 && elapsed_ms() > budget_ms) over_time = true;
    return over_time;
  };
  Eigen::VectorXd warm_supply_k = best.supply_k;
  // Depth-first search; a node is pruned when its bound cannot beat the incumbent.
  auto search = [&](auto&& self, int depth, double node_bound) -> void {
    if (stopped) return;
    if (out_of_budget()) {
      stopped = true;
      return;
    }
    ++nodes;
    if (!options.exhaustive && node_bound >= best.objective - 1e-12 * std::abs(best.objective)) {
      return;
    }
    if (depth == n_free) {
      // Warm start from the previous leaf: depth-first neighbours differ in few valves, so
      // their optima (and active sets) are close.
      const ComfortSolveContext::Leaf leaf = context.SolveLeaf(valves, warm_supply_k);
      all_leaves_exact = all_leaves_exact && leaf.ok;
      if (leaf.supply_k.size() > 0) warm_supply_k = leaf.supply_k;
      if (leaf.supply_k.size() > 0 && leaf.objective < best.objective) {
        best = leaf;
        best_valves = valves;
      }
      return;
    }
    const int room = order[depth];
    double child_bound[2];
    for (int8_t v : {kClosed, kOpen}) {
      valves[room] = v;
      // Small subtrees are not bounded: on the default house the interval bound pruned
      // 3-9% of the nodes with fewer than 32 leaves below, and one bound costs about a
      // third of a leaf QP, so bounding them cost more than it saved.
      child_bound[v] = options.exhaustive || n_free - (depth + 1) < kUnboundedLevels
                           ? -kInf
                           : context.LowerBound(valves, best.objective);
    }
    // Visit the more promising child first: lower bound, ties to the incumbent's choice.
    int8_t first = child_bound[kOpen] < child_bound[kClosed] ? kOpen : kClosed;
    if (child_bound[kOpen] == child_bound[kClosed]) first = best_valves[room];
    for (int8_t v : {first, static_cast<int8_t>(1 - first)}) {
      valves[room] = v;
      self(self, depth + 1, child_bound[v]);
    }
    valves[room] = kFree;
  };
  search(search, 0, -kInf);
  if (!in.first_supply_choices_k.empty()) {
    best = ChooseFirstSupply(context, in.first_supply_choices_k, in.min_first_supply_k, best_valves,
                             best, &all_leaves_exact);
  }

  std::vector<bool> open(n);
  for (int i = 0; i < n; ++i) open[i] = best_valves[i] == kOpen;
  ComfortMpcResult r = Evaluate(in, open, best.supply_k);
  r.objective = best.objective;
  r.outcome = stopped             ? SolveOutcome::kBudgetReached
              : !all_leaves_exact ? SolveOutcome::kNotConverged
                                  : SolveOutcome::kOptimal;
  r.nodes = nodes;
  r.qps_solved = context.qps_solved();
  r.solve_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return r;
}

}  // namespace heatmpc
