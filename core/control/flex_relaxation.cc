#include "core/control/internal/flex_relaxation.h"

#include <algorithm>
#include <cmath>

namespace heatmpc {
namespace {

using Vec4 = Eigen::Vector4d;
constexpr int kMaxConstraints = 8;
constexpr int kMaxIterations = 400;
// Tolerances in solver units (kW, DKK): far below anything a plan or a price can resolve,
// so the optimum and the bound agree to about 1e-8 DKK.
constexpr double kPrimalTolerance = 1e-9;
constexpr double kDualTolerance = 1e-8;
constexpr double kComplementarityTolerance = 1e-11;
constexpr double kMaxBarrierCurvature = 1e14;
constexpr double kMaxFractionToBoundary = 0.995;
// A grid cap at P_e,min leaves c2 and c3 no interior (e = P_e,min delta), where the
// interior-point method stalls. The relaxation keeps at least this electric range, kW: a
// superset, so its bound stays valid, and plans are evaluated at the true cap
// (EvaluateFlexPlan clamps to it).
constexpr double kMinimumElectricRangeKw = 1e-6;

// The step's electric maximum in the relaxation: its own (the cap when lower than P_e,max),
// at least kMinimumElectricRangeKw above P_e,min.
double RelaxedElectricMaxKw(const FlexProblem& p, const FlexHourData& d) {
  return std::max(d.electric_max_kw, p.electric_min_kw + kMinimumElectricRangeKw);
}

struct Step {
  int hour = 0;
  bool free = false;
  int m = 6;  // constraints
  Vec4 z;     // u, e, g, delta
  double c[kMaxConstraints];
  Vec4 grad[kMaxConstraints];
  double s[kMaxConstraints];
  double lambda[kMaxConstraints];
  double rp[kMaxConstraints];
  Vec4 rd;
  Eigen::Matrix4d m_block;
  Eigen::LDLT<Eigen::Matrix3d> r_factor;
  Eigen::Vector3d r_inv_m;
  Vec4 dz, dz_aff;
  double ds[kMaxConstraints], dl[kMaxConstraints], ds_aff[kMaxConstraints], dl_aff[kMaxConstraints];
};

void EvaluateConstraints(const FlexProblem& p, Step* st) {
  const FlexHourData& d = p.hours[st->hour];
  const double cop = d.cop_carnot;
  const double u = st->z(0), e = st->z(1), g = st->z(2), delta = st->z(3);
  st->c[0] = p.CurveKw(st->hour, e, delta) - u;
  st->grad[0] = Vec4(-1.0, cop * (p.c1 + 2.0 * p.c2_per_kw * e), 0.0, p.k0_kw + p.c0_kw * cop);
  st->c[1] = e - p.electric_min_kw * delta;
  st->grad[1] = Vec4(0.0, 1.0, 0.0, -p.electric_min_kw);
  const double e_max = RelaxedElectricMaxKw(p, d);  // P_e,max, or the grid's cap when lower
  st->c[2] = e_max * delta - e;
  st->grad[2] = Vec4(0.0, -1.0, 0.0, e_max);
  st->c[3] = u - d.heat_min_kw * delta;
  st->grad[3] = Vec4(1.0, 0.0, 0.0, -d.heat_min_kw);
  st->c[4] = g - e + d.pv_kw;
  st->grad[4] = Vec4(0.0, -1.0, 1.0, 0.0);
  st->c[5] = g;
  st->grad[5] = Vec4(0.0, 0.0, 1.0, 0.0);
  if (st->free) {
    st->c[6] = delta;
    st->grad[6] = Vec4(0.0, 0.0, 0.0, 1.0);
    st->c[7] = 1.0 - delta;
    st->grad[7] = Vec4(0.0, 0.0, 0.0, -1.0);
  }
}

double MaxStep(const double* x, const double* dx, int m, double tau) {
  double alpha = 1.0;
  for (int i = 0; i < m; ++i) {
    if (dx[i] < 0.0) alpha = std::min(alpha, -tau * x[i] / dx[i]);
  }
  return alpha;
}

}  // namespace

FlexRelaxationResult SolveFlexRelaxation(const FlexProblem& p, const std::vector<int8_t>& mode) {
  const int h = p.horizon;
  FlexRelaxationResult result;
  result.heat_kw = Eigen::VectorXd::Zero(h);
  result.electric_kw = Eigen::VectorXd::Zero(h);
  result.delta = Eigen::VectorXd::Zero(h);
  std::vector<int> active;
  for (int j = 0; j < h; ++j) {
    if (mode[j] != 0) active.push_back(j);
  }
  const int n = static_cast<int>(active.size());
  if (n == 0) {
    result.converged = true;
    result.objective_dkk = result.lower_bound_dkk = p.constant_dkk;
    return result;
  }
  Eigen::MatrixXd q_aa(n, n);
  Eigen::VectorXd q_a(n);
  for (int a = 0; a < n; ++a) {
    q_a(a) = p.gradient(active[a]);
    for (int b = 0; b < n; ++b) q_aa(a, b) = p.hessian(active[a], active[b]);
  }

  std::vector<Step> steps(n);
  int total_constraints = 0;
  for (int a = 0; a < n; ++a) {
    Step& st = steps[a];
    st.hour = active[a];
    st.free = mode[st.hour] < 0;
    st.m = st.free ? 8 : 6;
    total_constraints += st.m;
    const FlexHourData& d = p.hours[st.hour];
    const double delta = st.free ? 0.5 : 1.0;
    const double e = delta * 0.5 * (p.electric_min_kw + RelaxedElectricMaxKw(p, d));
    const double u = 0.5 * (d.heat_min_kw * delta + p.CurveKw(st.hour, e, delta));
    st.z = Vec4(u, e, std::max(e - d.pv_kw, 0.0) + 0.5, delta);
    EvaluateConstraints(p, &st);
    for (int i = 0; i < st.m; ++i) {
      st.s[i] = std::max(st.c[i], 0.1);
      st.lambda[i] = 1.0;
    }
  }

  Eigen::VectorXd u(n), grad_u(n), rhs_u(n), du(n);
  Eigen::MatrixXd schur(n, n);
  Eigen::LLT<Eigen::MatrixXd> schur_llt;
  auto objective = [&]() {
    double f = 0.5 * u.dot(q_aa * u) + q_a.dot(u) + p.constant_dkk;
    for (const Step& st : steps) {
      f += p.hours[st.hour].grid_cost_dkk_per_kw * st.z(2) +
           p.hours[st.hour].electric_cost_dkk_per_kw * st.z(1);
    }
    return f;
  };

  // Solves the condensed Newton system for complementarity residual rc (per constraint).
  auto solve = [&](const std::vector<std::array<double, kMaxConstraints>>& rc, bool affine) {
    for (int a = 0; a < n; ++a) {
      Step& st = steps[a];
      Vec4 rhs = -st.rd;
      for (int i = 0; i < st.m; ++i) {
        rhs -= st.grad[i] * (rc[a][i] / st.s[i] + st.lambda[i] / st.s[i] * st.rp[i]);
      }
      if (!st.free) rhs(3) = 0.0;
      rhs_u(a) = rhs(0) - st.r_inv_m.dot(rhs.tail<3>());
      st.dz = rhs;  // keep the right-hand side until du is known
    }
    du = schur_llt.solve(rhs_u);
    for (int a = 0; a < n; ++a) {
      Step& st = steps[a];
      Eigen::Vector3d rest = st.dz.tail<3>() - st.m_block.block<3, 1>(1, 0) * du(a);
      if (!st.free) rest(2) = 0.0;
      Vec4 dz;
      dz << du(a), st.r_factor.solve(rest);
      if (!st.free) dz(3) = 0.0;
      double* ds = affine ? st.ds_aff : st.ds;
      double* dl = affine ? st.dl_aff : st.dl;
      for (int i = 0; i < st.m; ++i) {
        ds[i] = st.grad[i].dot(dz) + st.rp[i];
        dl[i] = -(rc[a][i] + st.lambda[i] * ds[i]) / st.s[i];
      }
      (affine ? st.dz_aff : st.dz) = dz;
    }
  };

  std::vector<std::array<double, kMaxConstraints>> rc(n);
  for (int iter = 0; iter < kMaxIterations; ++iter) {
    result.iterations = iter;
    for (int a = 0; a < n; ++a) u(a) = steps[a].z(0);
    grad_u = q_aa * u + q_a;
    double mu = 0.0, max_rp = 0.0, max_rd = 0.0;
    for (int a = 0; a < n; ++a) {
      Step& st = steps[a];
      EvaluateConstraints(p, &st);
      st.rd = Vec4(grad_u(a), p.hours[st.hour].electric_cost_dkk_per_kw,
                   p.hours[st.hour].grid_cost_dkk_per_kw, 0.0);
      for (int i = 0; i < st.m; ++i) {
        st.rd -= st.lambda[i] * st.grad[i];
        st.rp[i] = st.c[i] - st.s[i];
        mu += st.s[i] * st.lambda[i];
        max_rp = std::max(max_rp, std::abs(st.rp[i]));
      }
      if (!st.free) st.rd(3) = 0.0;
      max_rd = std::max(max_rd, st.rd.cwiseAbs().maxCoeff());
    }
    mu /= total_constraints;
    if (max_rp <= kPrimalTolerance && max_rd <= kDualTolerance && mu <= kComplementarityTolerance) {
      result.converged = true;
      break;
    }

    // Newton matrix W + J' Sigma J, condensed onto u.
    schur = q_aa;
    bool factor_ok = true;
    for (int a = 0; a < n; ++a) {
      Step& st = steps[a];
      Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
      m(1, 1) = -st.lambda[0] * 2.0 * p.hours[st.hour].cop_carnot * p.c2_per_kw;
      for (int i = 0; i < st.m; ++i) {
        // Capped so an active bound (s -> 0) cannot swamp the 3x3 block in round-off.
        const double sigma_i = std::min(st.lambda[i] / st.s[i], kMaxBarrierCurvature);
        m.noalias() += sigma_i * st.grad[i] * st.grad[i].transpose();
      }
      if (!st.free) {
        m.row(3).setZero();
        m.col(3).setZero();
        m(3, 3) = 1.0;
      }
      st.m_block = m;
      st.r_factor.compute(m.block<3, 3>(1, 1));
      if (st.r_factor.info() != Eigen::Success) factor_ok = false;
      st.r_inv_m = st.r_factor.solve(m.block<3, 1>(1, 0));
      schur(a, a) += m(0, 0) - m.block<3, 1>(1, 0).dot(st.r_inv_m);
    }
    if (!factor_ok) break;
    // Q = 2 G'WG is only semidefinite (late steps barely move the room within the horizon);
    // round-off can then break the Cholesky factorisation near convergence. A tiny
    // diagonal shift keeps the Newton direction well defined.
    schur_llt.compute(schur);
    const double scale = 1.0 + schur.diagonal().cwiseAbs().maxCoeff();
    for (double shift = 1e-14; schur_llt.info() != Eigen::Success && shift < 1e-4; shift *= 100) {
      schur.diagonal().array() += shift * scale;
      schur_llt.compute(schur);
    }
    if (schur_llt.info() != Eigen::Success) break;

    // Predictor (affine scaling).
    for (int a = 0; a < n; ++a) {
      for (int i = 0; i < steps[a].m; ++i) rc[a][i] = steps[a].s[i] * steps[a].lambda[i];
    }
    solve(rc, true);
    double alpha_p = 1.0, alpha_d = 1.0;
    for (const Step& st : steps) {
      alpha_p = std::min(alpha_p, MaxStep(st.s, st.ds_aff, st.m, 1.0));
      alpha_d = std::min(alpha_d, MaxStep(st.lambda, st.dl_aff, st.m, 1.0));
    }
    double mu_aff = 0.0;
    for (const Step& st : steps) {
      for (int i = 0; i < st.m; ++i) {
        mu_aff += (st.s[i] + alpha_p * st.ds_aff[i]) * (st.lambda[i] + alpha_d * st.dl_aff[i]);
      }
    }
    mu_aff /= total_constraints;
    const double sigma = std::pow(std::clamp(mu_aff / mu, 0.0, 1.0), 3);

    // Corrector with centring.
    for (int a = 0; a < n; ++a) {
      const Step& st = steps[a];
      for (int i = 0; i < st.m; ++i) {
        rc[a][i] = st.s[i] * st.lambda[i] + st.ds_aff[i] * st.dl_aff[i] - sigma * mu;
      }
    }
    solve(rc, false);
    // Fraction to the boundary; below 1 even when mu underflows 1 - mu, so s and lambda stay
    // strictly positive (a degenerate off-like vertex drives all of a step's slacks to 0).
    const double tau = std::clamp(1.0 - mu, 0.99, kMaxFractionToBoundary);
    alpha_p = alpha_d = 1.0;
    for (const Step& st : steps) {
      alpha_p = std::min(alpha_p, MaxStep(st.s, st.ds, st.m, tau));
      alpha_d = std::min(alpha_d, MaxStep(st.lambda, st.dl, st.m, tau));
    }
    for (Step& st : steps) {
      st.z += alpha_p * st.dz;
      for (int i = 0; i < st.m; ++i) {
        st.s[i] += alpha_p * st.ds[i];
        st.lambda[i] += alpha_d * st.dl[i];
      }
    }
  }

  for (int a = 0; a < n; ++a) u(a) = steps[a].z(0);
  result.objective_dkk = objective();
  double lagrangian = result.objective_dkk;
  for (Step& st : steps) {
    EvaluateConstraints(p, &st);
    for (int i = 0; i < st.m; ++i) lagrangian -= st.lambda[i] * st.c[i];
    result.heat_kw(st.hour) = st.z(0);
    result.electric_kw(st.hour) = st.z(1);
    result.delta(st.hour) = st.free ? std::clamp(st.z(3), 0.0, 1.0) : 1.0;
  }
  result.lower_bound_dkk = lagrangian;
  return result;
}

}  // namespace heatmpc
