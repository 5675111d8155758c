#include "core/solvers/ipopt_qp.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <exception>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "core/solvers/ipopt_lock.h"

namespace heatmpc {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt treats |bound| >= 1e19 as infinite (option nlp_lower/upper_bound_inf).
double IpoptBound(double value) {
  if (value == std::numeric_limits<double>::infinity()) return 2e19;
  if (value == -std::numeric_limits<double>::infinity()) return -2e19;
  return value;
}

class QpTnlp : public Ipopt::TNLP {
 public:
  QpTnlp(const IpoptQp& qp, const Eigen::VectorXd& x_start) : qp_(qp), x_start_(x_start) {
    const int n = static_cast<int>(qp.gradient.size());
    constraints_.resize(qp.equality.rows() + qp.inequality.rows(), n);
    if (qp.equality.rows() > 0) constraints_.topRows(qp.equality.rows()) = qp.equality;
    if (qp.inequality.rows() > 0) constraints_.bottomRows(qp.inequality.rows()) = qp.inequality;
    for (int i = 0; i < constraints_.rows(); ++i) {
      for (int j = 0; j < n; ++j) {
        if (constraints_(i, j) != 0.0) jacobian_.push_back({i, j});
      }
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j) {
        if (qp.hessian(i, j) != 0.0 || i == j) hessian_.push_back({i, j});
      }
    }
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<Index>(qp_.gradient.size());
    m = static_cast<Index>(constraints_.rows());
    nnz_jac_g = static_cast<Index>(jacobian_.size());
    nnz_h_lag = static_cast<Index>(hessian_.size());
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = IpoptBound(qp_.lower(j));
      x_u[j] = IpoptBound(qp_.upper(j));
    }
    const Index p = static_cast<Index>(qp_.equality.rows());
    for (Index i = 0; i < m; ++i) {
      if (i < p) {
        g_l[i] = g_u[i] = qp_.equality_rhs(i);
      } else {
        g_l[i] = -2e19;
        g_u[i] = qp_.inequality_bound(i - p);
      }
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (init_x) {
      for (Index j = 0; j < n; ++j) x[j] = x_start_(j);
    }
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    Eigen::Map<const Eigen::VectorXd> xv(x, n);
    obj_value = 0.5 * xv.dot(qp_.hessian * xv) + qp_.gradient.dot(xv);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    Eigen::Map<const Eigen::VectorXd> xv(x, n);
    Eigen::Map<Eigen::VectorXd>(grad_f, n) = qp_.hessian * xv + qp_.gradient;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    Eigen::Map<const Eigen::VectorXd> xv(x, n);
    Eigen::Map<Eigen::VectorXd>(g, m) = constraints_ * xv;
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* i_row, Index* j_col,
                  Number* values) override {
    for (size_t k = 0; k < jacobian_.size(); ++k) {
      if (values == nullptr) {
        i_row[k] = jacobian_[k].first;
        j_col[k] = jacobian_[k].second;
      } else {
        values[k] = constraints_(jacobian_[k].first, jacobian_[k].second);
      }
    }
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* i_row, Index* j_col, Number* values) override {
    for (size_t k = 0; k < hessian_.size(); ++k) {
      if (values == nullptr) {
        i_row[k] = hessian_[k].first;
        j_col[k] = hessian_[k].second;
      } else {
        values[k] = obj_factor * qp_.hessian(hessian_[k].first, hessian_[k].second);
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    objective_ = obj_value;
  }

  const Eigen::VectorXd& solution() const { return solution_; }
  double objective() const { return objective_; }

 private:
  const IpoptQp& qp_;
  const Eigen::VectorXd& x_start_;
  Eigen::MatrixXd constraints_;
  std::vector<std::pair<int, int>> jacobian_, hessian_;
  Eigen::VectorXd solution_;
  double objective_ = 0.0;
};

}  // namespace

StatusOr<IpoptQpResult> SolveQpWithIpopt(const IpoptQp& qp, const Eigen::VectorXd& x_start,
                                         const IpoptQpOptions& options) {
  std::lock_guard<std::mutex> lock(IpoptProcessMutex());
  try {
    Ipopt::SmartPtr<QpTnlp> nlp = new QpTnlp(qp, x_start);
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetNumericValue("tol", options.tolerance);
    app->Options()->SetIntegerValue("max_iter", options.max_iterations);
    // Ipopt relaxes bounds by 1e-8 and accepts 1e-4 constraint violation by default, which
    // lets its objective undercut the true optimum; a reference must not do that.
    app->Options()->SetNumericValue("bound_relax_factor", 0.0);
    app->Options()->SetNumericValue("constr_viol_tol", 1e-9);
    // The problem is a QP: constant derivatives save Ipopt re-evaluations.
    app->Options()->SetStringValue("hessian_constant", "yes");
    app->Options()->SetStringValue("jac_c_constant", "yes");
    app->Options()->SetStringValue("jac_d_constant", "yes");
    app->Options()->SetStringValue("mehrotra_algorithm", "yes");
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      return Internal("Ipopt failed to initialise");
    }
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
    if (status != Ipopt::Solve_Succeeded && status != Ipopt::Solved_To_Acceptable_Level) {
      return Internal("Ipopt returned status " + std::to_string(static_cast<int>(status)));
    }
    IpoptQpResult result;
    result.x = nlp->solution();
    result.objective = nlp->objective();
    result.iterations = app->Statistics()->IterationCount();
    return result;
  } catch (const std::exception& e) {
    return Internal(std::string("Ipopt threw: ") + e.what());
  } catch (...) {
    return Internal("Ipopt threw an unknown exception");
  }
}

}  // namespace heatmpc
