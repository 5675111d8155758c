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

// Interval of a * x for x in [lo, hi].
void ScaleInterval(double a, double lo, double hi, double* out_lo, double* out_hi) {
  if (a >= 0.0) {
    *out_lo = a * lo;
    *out_hi = a * hi;
  } else {
    *out_lo = a * hi;
    *out_hi = a * lo;
  }
}

// Valve states in the search tree.
constexpr int8_t kFree = -1, kClosed = 0, kOpen = 1;

}  // namespace

// ---------------------------------------------------------------------------------------
// Internals shared by Solve and SolveForValves: one instance per solve.
class ComfortSolveContext {
 public:
  ComfortSolveContext(const ComfortMpc& mpc, const ComfortMpcInputs& in)
      : mpc_(mpc), in_(in), m_(mpc.model()), n_(m_.room_count()), hp_(mpc.horizon_steps()) {
    k_ = m_.water_specific_heat_j_per_kg_k() *
         m_.nominal_flow_kg_per_s().cwiseProduct(m_.floor_bias());
    disturbance_term_.resize(2 * n_, hp_);
    for (int l = 0; l < hp_; ++l) disturbance_term_.col(l) = m_.e_d() * in.forecast[l].AsVector();
    a_plus_ = m_.a_d().cwiseMax(0.0);
    a_minus_ = m_.a_d().cwiseMin(0.0);
  }

  struct Leaf {
    bool ok = false;
    double objective = kInf;
    Eigen::VectorXd supply_k;  // Hp
  };

  // The fixed-valve QP in y = [t; s], t_l = T_out,l - T_out,min, solved exactly.
  Leaf SolveLeaf(const std::vector<int8_t>& valves, const Eigen::VectorXd& warm_supply_k) {
    ++qps_solved_;
    const ComfortWeights& w = mpc_.weights();
    const int nv = hp_ + n_;
    const double t_min = mpc_.supply_min_k();
    Eigen::VectorXd kv(n_), flow_v(n_);
    for (int i = 0; i < n_; ++i) {
      kv(i) = valves[i] == kOpen ? k_(i) : 0.0;
      flow_v(i) = valves[i] == kOpen ? m_.nominal_flow_kg_per_s()(i) : 0.0;
    }
    const double c = m_.water_specific_heat_j_per_kg_k();
    const Eigen::VectorXd& a_ret = m_.return_factor();

    DenseQp qp;
    qp.hessian = Eigen::MatrixXd::Zero(nv, nv);
    qp.gradient = Eigen::VectorXd::Zero(nv);
    double constant = 0.0;
    // Adds weight * (c0 + g^T t)^2 to the objective.
    auto add_residual = [&](double weight, double c0, const Eigen::RowVectorXd& g) {
      qp.hessian.topLeftCorner(hp_, hp_).noalias() += (2.0 * weight) * g.transpose() * g;
      qp.gradient.head(hp_) += (2.0 * weight * c0) * g.transpose();
      constant += weight * c0 * c0;
    };
    qp.inequality.resize(2 * n_ * hp_, nv);
    qp.inequality.setZero();
    qp.inequality_bound.resize(2 * n_ * hp_);

    // Lifted state x_l = xc + xg t (eq. 8.36 with z substituted), propagated step by step.
    Eigen::VectorXd xc = in_.state_k;
    Eigen::MatrixXd xg = Eigen::MatrixXd::Zero(2 * n_, hp_);
    Eigen::RowVectorXd e_l(hp_);
    for (int l = 0; l < hp_; ++l) {
      e_l.setZero();
      e_l(l) = 1.0;
      // P_h,l = c sum_i qbar_i v_i (T_out,l - a_i T_f,l,i).
      const double ph_c = c * (flow_v.sum() * t_min - flow_v.cwiseProduct(a_ret).dot(xc.head(n_)));
      const Eigen::RowVectorXd ph_g =
          c * (flow_v.sum() * e_l - flow_v.cwiseProduct(a_ret).transpose() * xg.topRows(n_));
      double heat_weight = w.heat_per_w2;
      if (l == hp_ - 1) heat_weight += w.terminal_heat_per_w2;
      add_residual(heat_weight, ph_c - in_.heat_budget_w(l), ph_g);
      add_residual(w.supply_per_k2, t_min, e_l);
      // P_l = K_v (T_out,l - T_f,l).
      const Eigen::VectorXd p_c =
          kv.cwiseProduct(Eigen::VectorXd::Constant(n_, t_min) - xc.head(n_));
      Eigen::MatrixXd p_g = -(kv.asDiagonal() * xg.topRows(n_));
      p_g.col(l) += kv;
      xc = m_.a_d() * xc + disturbance_term_.col(l) + m_.b_d() * p_c;
      xg = m_.a_d() * xg + m_.b_d() * p_g;
      const bool terminal = l == hp_ - 1;
      for (int i = 0; i < n_; ++i) {
        const double room_weight = w.room_per_k2 + (terminal ? w.terminal_room_per_k2 : 0.0);
        add_residual(room_weight, xc(n_ + i) - in_.room_reference_k(i), xg.row(n_ + i));
        // T_f,l+1,i - s_i <= T_f,max + eps  and  -T_f,l+1,i - s_i <= -(T_f,min - eps).
        const int row = 2 * (l * n_ + i);
        qp.inequality.block(row, 0, 1, hp_) = xg.row(i);
        qp.inequality(row, hp_ + i) = -1.0;
        qp.inequality_bound(row) = mpc_.floor_max_k() - xc(i);
        qp.inequality.block(row + 1, 0, 1, hp_) = -xg.row(i);
        qp.inequality(row + 1, hp_ + i) = -1.0;
        qp.inequality_bound(row + 1) = xc(i) - mpc_.floor_min_k();
      }
    }
    for (int i = 0; i < n_; ++i) {
      qp.hessian(hp_ + i, hp_ + i) = 2.0 * w.floor_per_k2;
      qp.gradient(hp_ + i) = w.floor_per_k;
    }
    qp.lower = Eigen::VectorXd::Zero(nv);
    qp.upper = Eigen::VectorXd::Constant(nv, kInf);
    qp.upper.head(hp_).setConstant(mpc_.supply_max_k() - t_min);

    // Feasible start: the warm supply temperatures, slacks at their violations.
    Eigen::VectorXd y0 = Eigen::VectorXd::Zero(nv);
    y0.head(hp_) = (warm_supply_k.array() - t_min).cwiseMax(0.0).cwiseMin(qp.upper(0)).matrix();
    const Eigen::VectorXd excess = qp.inequality.leftCols(hp_) * y0.head(hp_) - qp.inequality_bound;
    for (int r = 0; r < excess.size(); ++r) {
      const int i = (r / 2) % n_;
      y0(hp_ + i) = std::max(y0(hp_ + i), excess(r));
    }
    const DenseQpResult solved = SolveDenseQp(qp, y0);
    Leaf leaf;
    if (solved.status != DenseQpStatus::kOptimal &&
        solved.status != DenseQpStatus::kMaxIterations) {
      return leaf;
    }
    leaf.ok = solved.status == DenseQpStatus::kOptimal;
    leaf.objective = solved.objective + constant;
    leaf.supply_k = solved.x.head(hp_).array() + t_min;
    return leaf;
  }

  // A valid lower bound on V over every valve vector that agrees with `valves` where it is
  // not kFree, and every supply trajectory in range.
  //
  // Proof: V is a sum of nonnegative terms, each a function of one predicted quantity
  // (T_r,l,i, P_h,l, T_out,l or s_i). Interval arithmetic below encloses each quantity over
  // the whole set (every allowed v, every T_out in [min, max], all slacks): for one valve
  // column the map (v_j, T_f,j, T_out) -> A_d(:,j) T_f,j + v_j B_d(:,j) k_j (T_out - T_f,j)
  // is affine in (T_f,j, T_out) for each v_j, so its range over a box is the sum of the
  // ranges of its terms, and the hull over v_j in {0, 1} (or the one allowed value) encloses
  // both; summing columns and E_d d_l encloses x_{l+1} (dropping correlations only widens
  // intervals). Each term is then at least its minimum over the enclosing interval
  // (a squared distance to the reference), and a sum of lower bounds bounds the sum.
  // So no leaf below the node has a smaller V. Nothing here assumes signs of A_d or B_d.
  double LowerBound(const std::vector<int8_t>& valves) const {
    const ComfortWeights& w = mpc_.weights();
    const double t_min = mpc_.supply_min_k(), t_max = mpc_.supply_max_k();
    const double c = m_.water_specific_heat_j_per_kg_k();
    Eigen::VectorXd lo = in_.state_k, hi = in_.state_k;
    Eigen::VectorXd next_lo(2 * n_), next_hi(2 * n_);
    Eigen::VectorXd slack = Eigen::VectorXd::Zero(n_);
    double bound = hp_ * w.supply_per_k2 * t_min * t_min;  // T_out >= T_out,min > 0 K
    for (int l = 0; l < hp_; ++l) {
      // P_h,l enclosure.
      double ph_lo = 0.0, ph_hi = 0.0;
      for (int j = 0; j < n_; ++j) {
        if (valves[j] == kClosed) continue;
        const double q = m_.nominal_flow_kg_per_s()(j), a = m_.return_factor()(j);
        double r_lo, r_hi;
        ScaleInterval(-a, lo(j), hi(j), &r_lo, &r_hi);
        double open_lo = c * q * (t_min + r_lo), open_hi = c * q * (t_max + r_hi);
        if (valves[j] == kFree) {
          open_lo = std::min(open_lo, 0.0);
          open_hi = std::max(open_hi, 0.0);
        }
        ph_lo += open_lo;
        ph_hi += open_hi;
      }
      double heat_weight = w.heat_per_w2 + (l == hp_ - 1 ? w.terminal_heat_per_w2 : 0.0);
      bound += heat_weight * DistanceSquared(in_.heat_budget_w(l), ph_lo, ph_hi);
      // State enclosure: room columns, then floor columns with their valve.
      next_lo = a_plus_.rightCols(n_) * lo.tail(n_) + a_minus_.rightCols(n_) * hi.tail(n_) +
                disturbance_term_.col(l);
      next_hi = a_plus_.rightCols(n_) * hi.tail(n_) + a_minus_.rightCols(n_) * lo.tail(n_) +
                disturbance_term_.col(l);
      for (int j = 0; j < n_; ++j) {
        for (int r = 0; r < 2 * n_; ++r) {
          double best_lo = kInf, best_hi = -kInf;
          const double a_rj = m_.a_d()(r, j);
          if (valves[j] != kOpen) {  // closed: A_d(r,j) T_f,j
            double v_lo, v_hi;
            ScaleInterval(a_rj, lo(j), hi(j), &v_lo, &v_hi);
            best_lo = std::min(best_lo, v_lo);
            best_hi = std::max(best_hi, v_hi);
          }
          if (valves[j] != kClosed) {  // open: (A_d - B_d k)(r,j) T_f,j + B_d k T_out
            const double bk = m_.b_d()(r, j) * k_(j);
            double v_lo, v_hi, s_lo, s_hi;
            ScaleInterval(a_rj - bk, lo(j), hi(j), &v_lo, &v_hi);
            ScaleInterval(bk, t_min, t_max, &s_lo, &s_hi);
            best_lo = std::min(best_lo, v_lo + s_lo);
            best_hi = std::max(best_hi, v_hi + s_hi);
          }
          next_lo(r) += best_lo;
          next_hi(r) += best_hi;
        }
      }
      lo = next_lo;
      hi = next_hi;
      const bool terminal = l == hp_ - 1;
      for (int i = 0; i < n_; ++i) {
        const double room_weight = w.room_per_k2 + (terminal ? w.terminal_room_per_k2 : 0.0);
        bound += room_weight * DistanceSquared(in_.room_reference_k(i), lo(n_ + i), hi(n_ + i));
        slack(i) = std::max({slack(i), lo(i) - mpc_.floor_max_k(), mpc_.floor_min_k() - hi(i)});
      }
    }
    for (int i = 0; i < n_; ++i)
      bound += w.floor_per_k * slack(i) + w.floor_per_k2 * slack(i) * slack(i);
    return bound;
  }

  int64_t qps_solved() const { return qps_solved_; }

 private:
  const ComfortMpc& mpc_;
  const ComfortMpcInputs& in_;
  const MultiZoneModel& m_;
  const int n_, hp_;
  Eigen::VectorXd k_;
  Eigen::MatrixXd disturbance_term_, a_plus_, a_minus_;
  int64_t qps_solved_ = 0;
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
}

Status ComfortMpc::ValidateInputs(const ComfortMpcInputs& in) const {
  const int n = model_.room_count(), hp = horizon_steps();
  if (in.state_k.size() != 2 * n || !in.state_k.allFinite()) {
    return InvalidArgument("state_k must hold " + std::to_string(2 * n) + " finite values");
  }
  if (static_cast<int>(in.forecast.size()) < hp) {
    return InvalidArgument("forecast must cover " + std::to_string(hp) + " steps");
  }
  for (int l = 0; l < hp; ++l) {
    if (!in.forecast[l].AsVector().allFinite()) {
      return InvalidArgument("forecast step " + std::to_string(l) + " is not finite");
    }
  }
  if (in.room_reference_k.size() != n || !in.room_reference_k.allFinite()) {
    return InvalidArgument("room_reference_k must hold " + std::to_string(n) + " finite values");
  }
  if (in.heat_budget_w.size() != hp || !in.heat_budget_w.allFinite()) {
    return InvalidArgument("heat_budget_w must hold " + std::to_string(hp) + " finite values");
  }
  return Status::Ok();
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
    r.heat_power_w(l) = model_.HeatConsumptionW(x, u);
    const double heat_error = r.heat_power_w(l) - in.heat_budget_w(l);
    r.cost.heat_tracking += w.heat_per_w2 * heat_error * heat_error;
    r.cost.supply_penalty += w.supply_per_k2 * u.supply_temperature_k * u.supply_temperature_k;
    x = model_.Step(x, u, in.forecast[l]);
    r.predicted_floor_temperature_k.col(l) = x.head(n);
    r.predicted_room_temperature_k.col(l) = x.tail(n);
    const Eigen::VectorXd room_error = x.tail(n) - in.room_reference_k;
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
  if (Status s = ValidateInputs(in); !s.ok()) return s;
  if (static_cast<int>(valves_open.size()) != model_.room_count()) {
    return InvalidArgument("valves_open must hold one entry per room");
  }
  const auto start = Clock::now();
  ComfortSolveContext context(*this, in);
  std::vector<int8_t> valves(valves_open.size());
  for (size_t i = 0; i < valves.size(); ++i) valves[i] = valves_open[i] ? kOpen : kClosed;
  const ComfortSolveContext::Leaf leaf = context.SolveLeaf(
      valves, Eigen::VectorXd::Constant(horizon_steps(), 0.5 * (supply_min_k_ + supply_max_k_)));
  if (leaf.supply_k.size() == 0) return Internal("fixed-valve QP failed");
  ComfortMpcResult r = Evaluate(in, valves_open, leaf.supply_k);
  r.objective = leaf.objective;
  r.proven_optimal = leaf.ok;
  r.nodes = 1;
  r.qps_solved = 1;
  r.solve_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return r;
}

StatusOr<ComfortMpcResult> ComfortMpc::Solve(const EstimatorState& estimate,
                                             const std::vector<Disturbance>& forecast,
                                             const Eigen::VectorXd& room_reference_k,
                                             const Eigen::VectorXd& heat_budget_w,
                                             const ComfortMpcOptions& options) const {
  return Solve(ComfortMpcInputs{estimate.mean, forecast, room_reference_k, heat_budget_w}, options);
}

StatusOr<ComfortMpcResult> ComfortMpc::Solve(const ComfortMpcInputs& in,
                                             const ComfortMpcOptions& options) const {
  if (Status s = ValidateInputs(in); !s.ok()) return s;
  const auto start = Clock::now();
  const double budget_ms =
      options.time_budget_ms > 0.0 ? options.time_budget_ms : config_.time_budget_ms;
  const int n = model_.room_count();
  ComfortSolveContext context(*this, in);

  // Branching order: the rooms whose valve matters most first (largest reference error),
  // so that interval bounds become decisive near the root.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  const Eigen::VectorXd room_error = in.state_k.tail(n) - in.room_reference_k;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return std::abs(room_error(a)) > std::abs(room_error(b)); });

  // Incumbent: open the rooms below their reference (never empty: the search never
  // returns nothing, however short the budget).
  std::vector<int8_t> best_valves(n);
  for (int i = 0; i < n; ++i) best_valves[i] = room_error(i) < 0.0 ? kOpen : kClosed;
  ComfortSolveContext::Leaf best = context.SolveLeaf(
      best_valves,
      Eigen::VectorXd::Constant(horizon_steps(), 0.5 * (supply_min_k_ + supply_max_k_)));
  if (best.supply_k.size() == 0) return Internal("fixed-valve QP failed");
  bool all_leaves_exact = best.ok;

  int64_t nodes = 0;
  bool stopped = false, over_time = false;
  std::vector<int8_t> valves(n, kFree);
  auto out_of_budget = [&]() {
    if (options.max_nodes > 0 && nodes >= options.max_nodes) return true;
    if ((nodes & 15) == 0 &&
        std::chrono::duration<double, std::milli>(Clock::now() - start).count() > budget_ms) {
      over_time = true;
    }
    return over_time;
  };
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
    if (depth == n) {
      const ComfortSolveContext::Leaf leaf = context.SolveLeaf(valves, best.supply_k);
      all_leaves_exact = all_leaves_exact && leaf.ok;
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
      child_bound[v] = options.exhaustive ? 0.0 : context.LowerBound(valves);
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

  std::vector<bool> open(n);
  for (int i = 0; i < n; ++i) open[i] = best_valves[i] == kOpen;
  ComfortMpcResult r = Evaluate(in, open, best.supply_k);
  r.objective = best.objective;
  r.proven_optimal = !stopped && all_leaves_exact;
  r.time_budget_exceeded = over_time;
  r.nodes = nodes;
  r.qps_solved = context.qps_solved();
  r.solve_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return r;
}

}  // namespace heatmpc
