#include "core/reference/comfort_reference.h"

#include <cmath>
#include <limits>

#include "core/solvers/ipopt_qp.h"

namespace heatmpc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

StatusOr<double> SolveComfortValvesWithIpopt(const ComfortMpc& mpc, const ComfortMpcInputs& in,
                                             const std::vector<bool>& valves_open,
                                             Eigen::VectorXd* supply_temperature_k) {
  if (Status s = ProblemsStatus("comfort MPC inputs", mpc.ValidateInputs(in)); !s.ok()) return s;
  const MultiZoneModel& m = mpc.model();
  const ComfortWeights& w = mpc.weights();
  const int n = m.room_count(), ns = 2 * n, hp = mpc.horizon_steps();
  // Variable layout.
  const int t0 = 0, x0 = hp, s0 = x0 + ns * hp, g0 = s0 + n, nv = g0 + n + 1;
  auto x_index = [&](int l, int state) { return x0 + (l - 1) * ns + state; };  // l = 1..Hp
  const double c = m.water_specific_heat_j_per_kg_k();
  Eigen::VectorXd kv = Eigen::VectorXd::Zero(n), qv = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    if (!valves_open[i]) continue;
    qv(i) = m.nominal_flow_kg_per_s()(i);
    kv(i) = c * qv(i) * m.floor_bias()(i);  // eq. 8.22: c qbar b
  }

  IpoptQp qp;
  qp.hessian = Eigen::MatrixXd::Zero(nv, nv);
  qp.gradient = Eigen::VectorXd::Zero(nv);
  double constant = 0.0;
  auto add_residual = [&](double weight, double c0, const Eigen::VectorXd& g) {
    qp.hessian.noalias() += (2.0 * weight) * g * g.transpose();
    qp.gradient += (2.0 * weight * c0) * g;
    constant += weight * c0 * c0;
  };

  // Dynamics (eq. 8.25 with D_1 z = B_d K_v (T_out 1 - T_f)).
  qp.equality = Eigen::MatrixXd::Zero(ns * hp, nv);
  qp.equality_rhs = Eigen::VectorXd::Zero(ns * hp);
  Eigen::MatrixXd closed_loop = m.a_d();
  closed_loop.leftCols(n) -= m.b_d() * kv.asDiagonal();
  const Eigen::VectorXd supply_column = m.b_d() * kv;
  for (int l = 0; l < hp; ++l) {
    const int row = l * ns;
    qp.equality.block(row, x_index(l + 1, 0), ns, ns) = Eigen::MatrixXd::Identity(ns, ns);
    qp.equality.block(row, t0 + l, ns, 1) = -supply_column;
    qp.equality_rhs.segment(row, ns) = mpc.KnownStepTermK(in, l);
    if (l == 0) {
      qp.equality_rhs.segment(row, ns) += closed_loop * in.state_k;
    } else {
      qp.equality.block(row, x_index(l, 0), ns, ns) = -closed_loop;
    }
  }

  // Cost of eq. 8.56: stage room and P_h errors, R T_out^2, gamma^T S gamma, floor slack.
  Eigen::VectorXd g(nv);
  for (int l = 0; l < hp; ++l) {
    // P_h,l = c sum_i qbar_i v_i w_i (T_out,l - r_i T_f,l,i) (ComfortMpc::heat_flow_weight).
    g.setZero();
    g(t0 + l) = c * qv.dot(mpc.heat_flow_weight());
    double c0 = -in.heat_budget_w(l);
    for (int i = 0; i < n; ++i) {
      const double coefficient =
          -c * qv(i) * mpc.heat_flow_weight()(i) * mpc.heat_return_factor()(i);
      if (l == 0) {
        c0 += coefficient * in.state_k(i);
      } else {
        g(x_index(l, i)) = coefficient;
      }
    }
    add_residual(w.heat_per_w2, c0, g);
    {
      // The heat pump cannot deliver negative heat: P_h,l >= 0, written -P_h,l <= 0 in kW
      // (a departure from the thesis, docs/comfort-mpc.md).
      qp.inequality.conservativeResize(qp.inequality.rows() + 1, nv);
      qp.inequality_bound.conservativeResize(qp.inequality_bound.size() + 1);
      const int r = static_cast<int>(qp.inequality.rows()) - 1;
      qp.inequality.row(r) = -1e-3 * g.transpose();
      qp.inequality_bound(r) = 1e-3 * (c0 + in.heat_budget_w(l) - in.min_heat_w);
    }
    if (l == hp - 1) {
      // -gamma_P <= P_h - B <= gamma_P, scaled by the Bryson scale of P_h.
      qp.inequality.conservativeResize(qp.inequality.rows() + 2, nv);
      qp.inequality_bound.conservativeResize(qp.inequality_bound.size() + 2);
      const int r = static_cast<int>(qp.inequality.rows()) - 2;
      const double scale = std::sqrt(w.terminal_heat_per_w2);
      qp.inequality.row(r) = scale * g.transpose();
      qp.inequality(r, g0 + n) = -1.0;
      qp.inequality_bound(r) = -scale * c0;
      qp.inequality.row(r + 1) = -scale * g.transpose();
      qp.inequality(r + 1, g0 + n) = -1.0;
      qp.inequality_bound(r + 1) = scale * c0;
    }
    g.setZero();
    g(t0 + l) = 1.0;
    add_residual(w.supply_per_k2, 0.0, g);
    for (int i = 0; i < n; ++i) {
      g.setZero();
      g(x_index(l + 1, n + i)) = 1.0;
      add_residual(w.room_per_k2, -in.room_reference_k(i), g);
    }
  }
  const int base = static_cast<int>(qp.inequality.rows());
  qp.inequality.conservativeResize(base + 2 * n + 2 * n * hp, nv);
  qp.inequality_bound.conservativeResize(base + 2 * n + 2 * n * hp);
  qp.inequality.bottomRows(2 * n + 2 * n * hp).setZero();
  const double room_scale = std::sqrt(w.terminal_room_per_k2);
  for (int i = 0; i < n; ++i) {
    // -gamma_i <= (T_r,Hp,i - r_i) sqrt(S) / sr <= gamma_i; cost gamma_i^2 (S folded in).
    const int r = base + 2 * i;
    qp.inequality(r, x_index(hp, n + i)) = room_scale;
    qp.inequality(r, g0 + i) = -1.0;
    qp.inequality_bound(r) = room_scale * in.room_reference_k(i);
    qp.inequality(r + 1, x_index(hp, n + i)) = -room_scale;
    qp.inequality(r + 1, g0 + i) = -1.0;
    qp.inequality_bound(r + 1) = -room_scale * in.room_reference_k(i);
    qp.hessian(g0 + i, g0 + i) += 2.0;
    // Softened floor bounds of eq. 8.32, l = 1..Hp.
    for (int l = 1; l <= hp; ++l) {
      const int f = base + 2 * n + 2 * ((l - 1) * n + i);
      qp.inequality(f, x_index(l, i)) = 1.0;
      qp.inequality(f, s0 + i) = -1.0;
      qp.inequality_bound(f) = mpc.floor_max_k();
      qp.inequality(f + 1, x_index(l, i)) = -1.0;
      qp.inequality(f + 1, s0 + i) = -1.0;
      qp.inequality_bound(f + 1) = -mpc.floor_min_k();
    }
    qp.hessian(s0 + i, s0 + i) += 2.0 * w.floor_per_k2;
    qp.gradient(s0 + i) += w.floor_per_k;
  }
  qp.hessian(g0 + n, g0 + n) += 2.0;
  qp.lower = Eigen::VectorXd::Constant(nv, -kInf);
  qp.upper = Eigen::VectorXd::Constant(nv, kInf);
  qp.lower.segment(t0, hp).setConstant(mpc.supply_min_k());
  qp.upper.segment(t0, hp).setConstant(mpc.supply_max_k());
  if (in.min_first_supply_k > 0.0) {
    qp.lower(t0) = std::clamp(in.min_first_supply_k, mpc.supply_min_k(), mpc.supply_max_k());
  }
  qp.lower.segment(s0, 2 * n + 1).setZero();

  // Start: mid supply temperature, simulated states, slacks just feasible.
  Eigen::VectorXd start = Eigen::VectorXd::Zero(nv);
  start.segment(t0, hp).setConstant(0.5 * (mpc.supply_min_k() + mpc.supply_max_k()));
  start(t0) = std::max(start(t0), qp.lower(t0));
  Eigen::VectorXd x = in.state_k;
  for (int l = 0; l < hp; ++l) {
    x = closed_loop * x + supply_column * start(t0 + l) + mpc.KnownStepTermK(in, l);
    start.segment(x_index(l + 1, 0), ns) = x;
  }
  const Eigen::VectorXd excess = qp.inequality * start - qp.inequality_bound;
  for (int r = 0; r < excess.size(); ++r) {
    for (int j = s0; j < nv; ++j) {
      if (qp.inequality(r, j) == -1.0) start(j) = std::max(start(j), excess(r) + 1.0);
    }
  }
  IpoptQpOptions options;
  options.tolerance = 1e-9;
  StatusOr<IpoptQpResult> solved = SolveQpWithIpopt(qp, start, options);
  if (!solved.ok()) return solved.status();
  if (supply_temperature_k != nullptr) *supply_temperature_k = solved->x.segment(t0, hp);
  return solved->objective + constant;
}

StatusOr<ComfortReferenceResult> SolveComfortByIpoptEnumeration(const ComfortMpc& mpc,
                                                                const ComfortMpcInputs& in) {
  const int n = mpc.model().room_count();
  if (n > 20) return InvalidArgument("enumeration is limited to 20 rooms");
  ComfortReferenceResult result;
  result.objective = kInf;
  const int64_t count = int64_t{1} << n;
  result.objective_by_valves.resize(count);
  for (int64_t b = 0; b < count; ++b) {
    std::vector<bool> valves(n);
    for (int i = 0; i < n; ++i) valves[i] = (b >> i) & 1;
    Eigen::VectorXd supply;
    StatusOr<double> v = SolveComfortValvesWithIpopt(mpc, in, valves, &supply);
    if (!v.ok()) return v.status();
    result.objective_by_valves[b] = *v;
    if (*v < result.objective) {
      result.objective = *v;
      result.valves_open = valves;
      result.supply_temperature_k = supply;
    }
  }
  return result;
}

}  // namespace heatmpc
