#include "core/reference/comfort_bonmin.h"

#include <BonBonminSetup.hpp>
#include <BonCbc.hpp>
#include <BonTMINLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <string>

#include "core/common/units.h"
#include "core/reference/bonmin_options.h"
#include "core/solvers/ipopt_lock.h"

namespace heatmpc {
namespace {

using Ipopt::Index;
using Ipopt::Number;
constexpr double kIpoptInf = 1e20;

// min 1/2 y^T H y + g^T y + constant  s.t.  row_lo <= A y <= row_hi, lower <= y <= upper,
// y_j integer where binary[j]. Dense storage, sparse interface.
struct Miqp {
  Eigen::MatrixXd hessian, rows;
  Eigen::VectorXd gradient, row_lo, row_hi, lower, upper, start;
  std::vector<bool> binary;
  double constant = 0.0;
};

class MiqpTminlp : public Bonmin::TMINLP {
 public:
  explicit MiqpTminlp(Miqp* p) : p_(p) {
    const int n = static_cast<int>(p->gradient.size());
    for (int r = 0; r < p->rows.rows(); ++r) {
      for (int j = 0; j < n; ++j) {
        if (p->rows(r, j) != 0.0) jac_.push_back({r, j});
      }
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j) {
        if (p->hessian(i, j) != 0.0) hess_.push_back({i, j});
      }
    }
    nonlinear_.assign(n, false);
    for (const auto& [i, j] : hess_) nonlinear_[i] = nonlinear_[j] = true;
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    Ipopt::TNLP::IndexStyleEnum& index_style) override {
    n = static_cast<Index>(p_->gradient.size());
    m = static_cast<Index>(p_->rows.rows());
    nnz_jac_g = static_cast<Index>(jac_.size());
    nnz_h_lag = static_cast<Index>(hess_.size());
    index_style = Ipopt::TNLP::C_STYLE;
    return true;
  }
  bool get_variables_types(Index n, VariableType* types) override {
    for (Index i = 0; i < n; ++i) types[i] = p_->binary[i] ? BINARY : CONTINUOUS;
    return true;
  }
  bool get_variables_linearity(Index n, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < n; ++i)
      types[i] = nonlinear_[i] ? Ipopt::TNLP::NON_LINEAR : Ipopt::TNLP::LINEAR;
    return true;
  }
  bool get_constraints_linearity(Index m, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < m; ++i) types[i] = Ipopt::TNLP::LINEAR;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = std::max(-kIpoptInf, p_->lower(i));
      x_u[i] = std::min(kIpoptInf, p_->upper(i));
    }
    for (Index r = 0; r < m; ++r) {
      g_l[r] = std::max(-kIpoptInf, p_->row_lo(r));
      g_u[r] = std::min(kIpoptInf, p_->row_hi(r));
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = p_->start(i);
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> y(x, n);
    f = 0.5 * y.dot(p_->hessian * y) + p_->gradient.dot(y) + p_->constant;
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> y(x, n);
    Eigen::Map<Eigen::VectorXd>(g, n) = p_->hessian * y + p_->gradient;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> y(x, n);
    Eigen::Map<Eigen::VectorXd>(g, m) = p_->rows * y;
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    for (size_t k = 0; k < jac_.size(); ++k) {
      if (values == nullptr) {
        rows[k] = jac_[k].first;
        cols[k] = jac_[k].second;
      } else {
        values[k] = p_->rows(jac_[k].first, jac_[k].second);
      }
    }
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* rows, Index* cols, Number* values) override {
    for (size_t k = 0; k < hess_.size(); ++k) {
      if (values == nullptr) {
        rows[k] = hess_[k].first;
        cols[k] = hess_[k].second;
      } else {
        values[k] = obj_factor * p_->hessian(hess_[k].first, hess_[k].second);
      }
    }
    return true;
  }
  // The answer is read from Bonmin::Bab::bestSolution().
  void finalize_solution(Bonmin::TMINLP::SolverReturn, Index, const Number*, Number) override {}
  const BranchingInfo* branchingInfo() const override { return nullptr; }
  const SosInfo* sosConstraints() const override { return nullptr; }

 private:
  Miqp* p_;
  std::vector<std::pair<int, int>> jac_, hess_;
  std::vector<bool> nonlinear_;
};

// Builds the MLD problem described in the header. `layout` names the variable offsets.
struct Layout {
  int n = 0, hp = 0, ns = 0;
  int t0 = 0, x0 = 0, v0 = 0, zf0 = 0, zo0 = 0, s0 = 0, g0 = 0, nv = 0;
  int x(int l, int state) const { return x0 + (l - 1) * ns + state; }  // l = 1..Hp
  int zf(int l, int i) const { return zf0 + l * n + i; }               // l = 0..Hp-1
  int zo(int l, int i) const { return zo0 + l * n + i; }
};

Miqp BuildMld(const ComfortMpc& mpc, const ComfortMpcInputs& in, const Layout& L, double floor_lo_c,
              double floor_hi_c) {
  const MultiZoneModel& m = mpc.model();
  const ComfortWeights& w = mpc.weights();
  const int n = L.n, hp = L.hp, ns = L.ns;
  const double c = m.water_specific_heat_j_per_kg_k();
  // The tracked heat's flows and return factors (ComfortMpc::heat_flow_weight).
  const Eigen::VectorXd q = m.nominal_flow_kg_per_s().cwiseProduct(mpc.heat_flow_weight());
  const Eigen::VectorXd& a = mpc.heat_return_factor();
  const Eigen::VectorXd k = c * m.nominal_flow_kg_per_s().cwiseProduct(m.floor_bias());  // eq. 8.22
  const double t_lo_c = CelsiusFromKelvin(mpc.supply_min_k());
  const double t_hi_c = CelsiusFromKelvin(mpc.supply_max_k());

  Miqp p;
  p.hessian = Eigen::MatrixXd::Zero(L.nv, L.nv);
  p.gradient = Eigen::VectorXd::Zero(L.nv);
  p.lower = Eigen::VectorXd::Constant(L.nv, -kIpoptInf);
  p.upper = Eigen::VectorXd::Constant(L.nv, kIpoptInf);
  p.binary.assign(L.nv, false);
  std::vector<Eigen::VectorXd> row_list;
  std::vector<double> lo_list, hi_list;
  auto add_row = [&](const Eigen::VectorXd& row, double lo, double hi) {
    row_list.push_back(row);
    lo_list.push_back(lo);
    hi_list.push_back(hi);
  };
  auto add_residual = [&](double weight, double c0, const Eigen::VectorXd& g) {
    p.hessian.noalias() += (2.0 * weight) * g * g.transpose();
    p.gradient += (2.0 * weight * c0) * g;
    p.constant += weight * c0 * c0;
  };

  for (int l = 0; l < hp; ++l) {
    p.lower(L.t0 + l) = t_lo_c;
    p.upper(L.t0 + l) = t_hi_c;
    if (l == 0 && in.min_first_supply_k > 0.0) {
      p.lower(L.t0) = std::clamp(CelsiusFromKelvin(in.min_first_supply_k), t_lo_c, t_hi_c);
    }
  }
  for (int i = 0; i < n; ++i) {
    p.lower(L.v0 + i) = 0.0;
    p.upper(L.v0 + i) = 1.0;
    p.binary[L.v0 + i] = true;
    p.lower(L.s0 + i) = 0.0;
  }
  for (int i = 0; i <= n; ++i) p.lower(L.g0 + i) = 0.0;

  // Dynamics in Celsius: x'_{l+1} = A_d x'_l + B_d K (z_out - z_f) + E_d d_l + off (A_d 1 - 1).
  const Eigen::VectorXd shift =
      kZeroCelsiusInKelvin * (m.a_d() * Eigen::VectorXd::Ones(ns) - Eigen::VectorXd::Ones(ns));
  const Eigen::VectorXd x_init_c = in.state_k.array() - kZeroCelsiusInKelvin;
  Eigen::VectorXd row(L.nv);
  for (int l = 0; l < hp; ++l) {
    const Eigen::VectorXd rhs_const = mpc.KnownStepTermK(in, l) + shift;
    for (int r = 0; r < ns; ++r) {
      row.setZero();
      row(L.x(l + 1, r)) = 1.0;
      double rhs = rhs_const(r);
      for (int s = 0; s < ns; ++s) {
        if (l == 0) {
          rhs += m.a_d()(r, s) * x_init_c(s);
        } else {
          row(L.x(l, s)) -= m.a_d()(r, s);
        }
      }
      for (int j = 0; j < n; ++j) {
        const double bk = m.b_d()(r, j) * k(j);
        row(L.zo(l, j)) -= bk;
        row(L.zf(l, j)) += bk;
      }
      add_row(row, rhs, rhs);
    }
  }
  // Products (eq. 8.21) by big-M (eq. 8.31): z in [lo v, hi v] and z - T in
  // [-hi (1 - v), -lo (1 - v)]. z_f,0 = T_f,0 v is linear (T_f,0 is known).
  auto add_product = [&](int z, int v, int temp, double lo, double hi) {
    row.setZero();
    row(z) = 1.0;
    row(v) = -hi;
    add_row(row, -kIpoptInf, 0.0);  // z <= hi v
    row(v) = -lo;
    add_row(row, 0.0, kIpoptInf);  // z >= lo v
    row.setZero();
    row(z) = 1.0;
    row(temp) = -1.0;
    row(v) = -lo;
    add_row(row, -kIpoptInf, -lo);  // z <= T - lo (1 - v)
    row(v) = -hi;
    add_row(row, -hi, kIpoptInf);  // z >= T - hi (1 - v)
  };
  for (int i = 0; i < n; ++i) {
    row.setZero();
    row(L.zf(0, i)) = 1.0;
    row(L.v0 + i) = -x_init_c(i);
    add_row(row, 0.0, 0.0);
    for (int l = 0; l < hp; ++l) {
      add_product(L.zo(l, i), L.v0 + i, L.t0 + l, t_lo_c, t_hi_c);
      if (l > 0) add_product(L.zf(l, i), L.v0 + i, L.x(l, i), floor_lo_c, floor_hi_c);
    }
  }
  // P_h,l = c sum_i q_i (z_out - a_i z_f) in kelvin = c sum_i q_i (z'_out - a_i z'_f +
  // off (1 - a_i) v_i) (eq. 8.27 / 3.34), hard P_h >= 0, tracked against B_l.
  Eigen::VectorXd heat_row(L.nv);
  for (int l = 0; l < hp; ++l) {
    heat_row.setZero();
    for (int i = 0; i < n; ++i) {
      heat_row(L.zo(l, i)) = c * q(i);
      heat_row(L.zf(l, i)) = -c * q(i) * a(i);
      heat_row(L.v0 + i) = c * q(i) * kZeroCelsiusInKelvin * (1.0 - a(i));
    }
    add_row(1e-3 * heat_row, 1e-3 * in.min_heat_w, kIpoptInf);  // in kW, P_h >= P_min
    add_residual(w.heat_per_w2, -in.heat_budget_w(l), heat_row);
    // R T_out^2 on the kelvin supply temperature.
    row.setZero();
    row(L.t0 + l) = 1.0;
    add_residual(w.supply_per_k2, kZeroCelsiusInKelvin, row);
    for (int i = 0; i < n; ++i) {
      row.setZero();
      row(L.x(l + 1, n + i)) = 1.0;
      add_residual(w.room_per_k2, -(in.room_reference_k(i) - kZeroCelsiusInKelvin), row);
      // Softened floor band (eq. 8.32 with eps), l = 1..Hp.
      row.setZero();
      row(L.x(l + 1, i)) = 1.0;
      row(L.s0 + i) = -1.0;
      add_row(row, -kIpoptInf, mpc.floor_max_k() - kZeroCelsiusInKelvin);
      row(L.s0 + i) = 1.0;
      add_row(row, mpc.floor_min_k() - kZeroCelsiusInKelvin, kIpoptInf);
    }
    if (l == hp - 1) {
      // Terminal constraint (eq. 8.59) in Bryson units: |e| sqrt(S) / scale <= gamma.
      const double heat_scale = std::sqrt(w.terminal_heat_per_w2);
      heat_row *= heat_scale;
      heat_row(L.g0 + n) = -1.0;
      add_row(heat_row, -kIpoptInf, heat_scale * in.heat_budget_w(l));
      heat_row(L.g0 + n) = 1.0;
      add_row(heat_row, heat_scale * in.heat_budget_w(l), kIpoptInf);
      const double room_scale = std::sqrt(w.terminal_room_per_k2);
      for (int i = 0; i < n; ++i) {
        const double ref_c = in.room_reference_k(i) - kZeroCelsiusInKelvin;
        row.setZero();
        row(L.x(hp, n + i)) = room_scale;
        row(L.g0 + i) = -1.0;
        add_row(row, -kIpoptInf, room_scale * ref_c);
        row(L.g0 + i) = 1.0;
        add_row(row, room_scale * ref_c, kIpoptInf);
      }
    }
  }
  for (int i = 0; i <= n; ++i) p.hessian(L.g0 + i, L.g0 + i) += 2.0;  // gamma^T gamma
  for (int i = 0; i < n; ++i) {
    p.hessian(L.s0 + i, L.s0 + i) += 2.0 * w.floor_per_k2;
    p.gradient(L.s0 + i) += w.floor_per_k;
  }

  p.rows.resize(static_cast<Eigen::Index>(row_list.size()), L.nv);
  p.row_lo.resize(p.rows.rows());
  p.row_hi.resize(p.rows.rows());
  for (size_t r = 0; r < row_list.size(); ++r) {
    p.rows.row(r) = row_list[r].transpose();
    p.row_lo(r) = lo_list[r];
    p.row_hi(r) = hi_list[r];
  }
  // Start: all valves closed, mid supply, simulated free-running states.
  p.start = Eigen::VectorXd::Zero(L.nv);
  p.start.segment(L.t0, hp).setConstant(0.5 * (t_lo_c + t_hi_c));
  p.start(L.t0) = std::max(p.start(L.t0), p.lower(L.t0));
  Eigen::VectorXd x = x_init_c;
  for (int l = 0; l < hp; ++l) {
    x = m.a_d() * x + mpc.KnownStepTermK(in, l) + shift;
    p.start.segment(L.x(l + 1, 0), ns) = x;
  }
  return p;
}

}  // namespace

StatusOr<ComfortBonminResult> SolveComfortWithBonmin(const ComfortMpc& mpc,
                                                     const ComfortMpcInputs& in,
                                                     double time_limit_s) {
  if (Status s = ProblemsStatus("comfort MPC inputs", mpc.ValidateInputs(in)); !s.ok()) return s;
  const auto start = std::chrono::steady_clock::now();
  Layout L;
  L.n = mpc.model().room_count();
  L.hp = mpc.horizon_steps();
  L.ns = 2 * L.n;
  L.t0 = 0;
  L.x0 = L.hp;
  L.v0 = L.x0 + L.ns * L.hp;
  L.zf0 = L.v0 + L.n;
  L.zo0 = L.zf0 + L.n * L.hp;
  L.s0 = L.zo0 + L.n * L.hp;
  L.g0 = L.s0 + L.n;
  L.nv = L.g0 + L.n + 1;
  // Big-M bounds on T_f (eq. 8.31): the floor band widened by 5 K and stretched to cover
  // the initial floors and the highest supply temperature, so the floors of any sensible
  // plan over one hour stay inside (see the header).
  const Eigen::VectorXd floors_c = in.state_k.head(L.n).array() - kZeroCelsiusInKelvin;
  ComfortBonminResult result;
  result.floor_envelope_lo_c =
      std::min(mpc.floor_min_k() - kZeroCelsiusInKelvin, floors_c.minCoeff()) - 5.0;
  result.floor_envelope_hi_c =
      std::max(CelsiusFromKelvin(mpc.supply_max_k()), floors_c.maxCoeff()) + 5.0;
  Miqp p = BuildMld(mpc, in, L, result.floor_envelope_lo_c, result.floor_envelope_hi_c);

  std::lock_guard<std::mutex> lock(IpoptProcessMutex());
  try {
    Ipopt::SmartPtr<Bonmin::TMINLP> tminlp = new MiqpTminlp(&p);
    Bonmin::BonminSetup bonmin;
    ConfigureReferenceBonminBb(&bonmin, time_limit_s, 1e-7);  // gap below the tests' 1e-6
    bonmin.initialize(tminlp);
    Bonmin::Bab bb;
    bb(bonmin);
    if (bb.bestSolution() == nullptr) return Unavailable("Bonmin found no solution in time");
    const Eigen::Map<const Eigen::VectorXd> y(bb.bestSolution(), L.nv);
    result.objective = 0.5 * y.dot(p.hessian * y) + p.gradient.dot(y) + p.constant;
    result.supply_temperature_k = y.segment(L.t0, L.hp).array() + kZeroCelsiusInKelvin;
    result.valves_open.resize(L.n);
    for (int i = 0; i < L.n; ++i) result.valves_open[i] = y(L.v0 + i) > 0.5;
    result.optimal = bb.mipStatus() == Bonmin::Bab::FeasibleOptimal;
  } catch (const std::exception& e) {
    return Internal(std::string("Bonmin threw: ") + e.what());
  } catch (...) {
    return Internal("Bonmin threw an exception");
  }
  result.solve_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace heatmpc
