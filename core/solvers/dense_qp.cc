#include "core/solvers/dense_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace heatmpc {
namespace {

enum class BoundState { kFree, kAtLower, kAtUpper };

}  // namespace

const char* DenseQpStatusName(DenseQpStatus status) {
  switch (status) {
    case DenseQpStatus::kOptimal:
      return "optimal";
    case DenseQpStatus::kInfeasibleStart:
      return "infeasible start";
    case DenseQpStatus::kMaxIterations:
      return "max iterations";
    case DenseQpStatus::kNumericalError:
      return "numerical error";
  }
  return "unknown";
}

namespace {

// The method, with its work vectors of at most kMaxVec and its KKT matrices of at most
// kMaxKkt rows: small problems (the comfort MPC's 4-variable QPs) keep them on the stack,
// where heap allocation had cost more than the factorisations.
template <int kMaxVec, int kMaxKkt>
DenseQpResult SolveDenseQpImpl(const DenseQp& qp, const Eigen::VectorXd& x_start,
                               const DenseQpOptions& options) {
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVec, 1>;
  using KktVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxKkt, 1>;
  using KktMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxKkt, kMaxKkt>;
  const int n = static_cast<int>(qp.gradient.size());
  const int m = static_cast<int>(qp.inequality_bound.size());
  const double tol = options.feasibility_tolerance;
  const int max_iterations =
      options.max_iterations > 0 ? options.max_iterations : 10 * (n + m) + 50;
  DenseQpResult result;
  result.x = x_start;
  result.inequality_multiplier = Eigen::VectorXd::Zero(m);
  result.bound_multiplier = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd& x = result.x;

  // Feasibility of the start, with a tolerance relative to the size of each bound.
  std::vector<BoundState> bound_state(n, BoundState::kFree);
  for (int j = 0; j < n; ++j) {
    const bool has_lower = std::isfinite(qp.lower(j)), has_upper = std::isfinite(qp.upper(j));
    const double lower_tol = tol * (1.0 + std::abs(qp.lower(j)));
    const double upper_tol = tol * (1.0 + std::abs(qp.upper(j)));
    if ((has_lower && x(j) - qp.lower(j) < -lower_tol) ||
        (has_upper && qp.upper(j) - x(j) < -upper_tol)) {
      result.status = DenseQpStatus::kInfeasibleStart;
      return result;
    }
    // The initial working set holds every bound active at the start; bounds on one
    // variable are distinct unit rows, so this set is linearly independent.
    if (has_lower && x(j) - qp.lower(j) <= lower_tol) {
      bound_state[j] = BoundState::kAtLower;
      x(j) = qp.lower(j);
    } else if (has_upper && qp.upper(j) - x(j) <= upper_tol) {
      bound_state[j] = BoundState::kAtUpper;
      x(j) = qp.upper(j);
    }
  }
  if (m > 0) {
    const Vec residual = qp.inequality * x - qp.inequality_bound;
    for (int i = 0; i < m; ++i) {
      if (residual(i) > tol * (1.0 + std::abs(qp.inequality_bound(i)))) {
        result.status = DenseQpStatus::kInfeasibleStart;
        return result;
      }
    }
  }

  std::vector<int> active;  // active general constraints
  std::vector<char> is_active(m, 0);
  std::vector<int> free_index;
  if (options.start_with_active_rows && m > 0) {
    for (int j = 0; j < n; ++j) {
      if (bound_state[j] == BoundState::kFree) free_index.push_back(j);
    }
    const Vec residual = qp.inequality * x - qp.inequality_bound;
    KktMat rows(0, static_cast<int>(free_index.size()));
    for (int i = 0; i < m; ++i) {
      if (residual(i) < -tol * (1.0 + std::abs(qp.inequality_bound(i)))) continue;
      if (rows.rows() + 1 > static_cast<int>(free_index.size())) break;
      KktMat candidate(rows.rows() + 1, rows.cols());
      candidate.topRows(rows.rows()) = rows;
      for (size_t a = 0; a < free_index.size(); ++a)
        candidate(rows.rows(), a) = qp.inequality(i, free_index[a]);
      // Keep the working set linearly independent (the KKT matrix must be nonsingular).
      Eigen::ColPivHouseholderQR<KktMat> qr(candidate.transpose());
      qr.setThreshold(1e-10);
      if (qr.rank() < candidate.rows()) continue;
      rows = candidate;
      active.push_back(i);
      is_active[i] = 1;
    }
  }
  Vec p(n), lambda, q, stationarity, gp, gx;
  result.status = DenseQpStatus::kMaxIterations;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    result.iterations = iteration + 1;
    q.noalias() = qp.hessian * x;
    q += qp.gradient;
    free_index.clear();
    for (int j = 0; j < n; ++j) {
      if (bound_state[j] == BoundState::kFree) free_index.push_back(j);
    }
    const int nf = static_cast<int>(free_index.size());
    const int na = static_cast<int>(active.size());
    // Equality-constrained step over the free variables (N&W eq. 16.39):
    //   [H_FF  G_CF^T] [p_F]   [-q_F]
    //   [G_CF  0     ] [lam] = [ 0  ]
    p.setZero();
    lambda.setZero(na);
    if (nf > 0) {
      KktMat kkt = KktMat::Zero(nf + na, nf + na);
      KktVec rhs = KktVec::Zero(nf + na);
      for (int a = 0; a < nf; ++a) {
        for (int b = 0; b < nf; ++b) kkt(a, b) = qp.hessian(free_index[a], free_index[b]);
        rhs(a) = -q(free_index[a]);
      }
      for (int c = 0; c < na; ++c) {
        for (int a = 0; a < nf; ++a) {
          kkt(nf + c, a) = kkt(a, nf + c) = qp.inequality(active[c], free_index[a]);
        }
      }
      const KktVec solution = Eigen::PartialPivLU<KktMat>(kkt).solve(rhs);
      if (!solution.allFinite()) {
        result.status = DenseQpStatus::kNumericalError;
        break;
      }
      for (int a = 0; a < nf; ++a) p(free_index[a]) = solution(a);
      lambda = solution.tail(na);
    }
    const double step_scale = 1.0 + x.lpNorm<Eigen::Infinity>();
    if (p.template lpNorm<Eigen::Infinity>() <= 1e-12 * step_scale) {
      // x minimises over the working set: check the multipliers' signs.
      stationarity = q;
      for (int c = 0; c < na; ++c)
        stationarity += lambda(c) * qp.inequality.row(active[c]).transpose();
      const double multiplier_tol = tol * (1.0 + q.template lpNorm<Eigen::Infinity>());
      double most_negative = -multiplier_tol;
      int drop_general = -1, drop_bound = -1;
      for (int c = 0; c < na; ++c) {
        if (lambda(c) < most_negative) {
          most_negative = lambda(c);
          drop_general = c;
          drop_bound = -1;
        }
      }
      for (int j = 0; j < n; ++j) {
        if (bound_state[j] == BoundState::kFree) continue;
        // Row +e_j for an upper bound, -e_j for a lower bound: sign * nu_j = -stationarity_j.
        const double sign = bound_state[j] == BoundState::kAtUpper ? 1.0 : -1.0;
        const double nu = -sign * stationarity(j);
        if (nu < most_negative) {
          most_negative = nu;
          drop_bound = j;
          drop_general = -1;
        }
      }
      if (drop_general < 0 && drop_bound < 0) {
        result.status = DenseQpStatus::kOptimal;
        for (int c = 0; c < na; ++c) result.inequality_multiplier(active[c]) = lambda(c);
        for (int j = 0; j < n; ++j) {
          if (bound_state[j] != BoundState::kFree) result.bound_multiplier(j) = -stationarity(j);
        }
        break;
      }
      if (drop_general >= 0) {
        is_active[active[drop_general]] = 0;
        active.erase(active.begin() + drop_general);
      } else {
        bound_state[drop_bound] = BoundState::kFree;
      }
      continue;
    }
    // Longest feasible step along p, up to 1 (N&W eq. 16.41).
    double alpha = 1.0;
    int block_general = -1, block_bound = -1;
    bool block_upper = false;
    for (int j : free_index) {
      if (p(j) > 0.0 && std::isfinite(qp.upper(j))) {
        const double a = (qp.upper(j) - x(j)) / p(j);
        if (a < alpha) alpha = a, block_bound = j, block_upper = true, block_general = -1;
      } else if (p(j) < 0.0 && std::isfinite(qp.lower(j))) {
        const double a = (qp.lower(j) - x(j)) / p(j);
        if (a < alpha) alpha = a, block_bound = j, block_upper = false, block_general = -1;
      }
    }
    if (m > 0) {
      gp.noalias() = qp.inequality * p;
      gx.noalias() = qp.inequality * x;
      for (int i = 0; i < m; ++i) {
        if (is_active[i] || gp(i) <= 1e-14 *
                                         (1.0 + qp.inequality.row(i).lpNorm<Eigen::Infinity>()) *
                                         p.template lpNorm<Eigen::Infinity>())
          continue;
        const double a = (qp.inequality_bound(i) - gx(i)) / gp(i);
        if (a < alpha) alpha = a, block_general = i, block_bound = -1;
      }
    }
    alpha = std::max(alpha, 0.0);
    x += alpha * p;
    if (block_bound >= 0) {
      bound_state[block_bound] = block_upper ? BoundState::kAtUpper : BoundState::kAtLower;
      x(block_bound) = block_upper ? qp.upper(block_bound) : qp.lower(block_bound);
    } else if (block_general >= 0) {
      active.push_back(block_general);
      is_active[block_general] = 1;
    }
  }
  result.objective = 0.5 * x.dot(qp.hessian * x) + qp.gradient.dot(x);
  return result;
}

}  // namespace

DenseQpResult SolveDenseQp(const DenseQp& qp, const Eigen::VectorXd& x_start,
                           const DenseQpOptions& options) {
  constexpr int kSmall = 8;
  if (qp.gradient.size() <= kSmall && qp.inequality_bound.size() <= kSmall) {
    return SolveDenseQpImpl<kSmall, 2 * kSmall>(qp, x_start, options);
  }
  return SolveDenseQpImpl<Eigen::Dynamic, Eigen::Dynamic>(qp, x_start, options);
}

}  // namespace heatmpc
