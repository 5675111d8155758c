#include "core/reference/flex_reference.h"

#include <BonBonminSetup.hpp>
#include <BonCbc.hpp>
#include <BonTMINLP.hpp>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <string>

#include "core/common/units.h"
#include "core/model/heat_pump_model.h"
#include "core/model/single_zone_model.h"
#include "core/reference/bonmin_options.h"
#include "core/solvers/ipopt_lock.h"

namespace heatmpc {
namespace {

using Ipopt::Index;
using Ipopt::Number;
constexpr double kInf = 1e20;    // Ipopt's infinity
constexpr int kVarsPerStep = 6;  // u, e, g, delta (kW, kW, kW, -), T_f, T_r (K) at the end
enum Var { kU = 0, kE = 1, kG = 2, kDelta = 3, kTf = 4, kTr = 5 };

// The part of the history the rules look at: the trailing run, preceded by the opposite
// value (the run is taken to have started at its first entry). Earlier switches, e.g. a
// manual restart that broke the minimum off-time, no longer bind.
std::vector<int> TrailingRun(const std::vector<bool>& history) {
  std::vector<int> past;
  if (history.empty()) return past;
  const bool last = history.back();
  size_t run = 0;
  while (run < history.size() && history[history.size() - 1 - run] == last) ++run;
  past.push_back(last ? 0 : 1);
  past.insert(past.end(), run, last ? 1 : 0);
  return past;
}

struct LinearRow {
  std::vector<std::pair<int, double>> terms;
  double lower = -kInf, upper = kInf;
};

// The MINLP in the sparse form: states as variables, dynamics as equalities.
class FlexNlp {
 public:
  FlexNlp(const HouseConfig& house, const SingleZoneModel& model, const FlexMpcInput& input,
          const std::vector<int8_t>* fixed_schedule, bool switching_rows)
      : input_(input), h_(house.flex_mpc.horizon_steps) {
    const HeatPumpConfig& hp = house.heat_pump;
    HeatPumpModel pump(hp);
    const double step_h = house.flex_mpc.sample_time_s / kSecondsPerHour;
    const double supply_k =
        std::clamp(input.supply_temperature_k, KelvinFromCelsius(hp.supply_temperature_min_c),
                   KelvinFromCelsius(hp.supply_temperature_max_c));
    for (int j = 0; j < h_; ++j) {
      // Lift floor of 5 K: the same decision as FlexMpc (docs/flex-mpc.md).
      const double ambient_k = std::min(input.ambient_temperature_k[j], supply_k - 5.0);
      cop_.push_back(*HeatPumpModel::CarnotCop(supply_k, ambient_k));
      heat_min_kw_.push_back(pump.MinHeatPowerW(cop_.back()) / 1000.0);
      // Import and export apart (docs/flex-mpc.md): p_i g - p_x (P_pv - e + g) with the
      // export price at most the import price, written here as the money on g and on e.
      const double import_price = std::max(input.price_dkk_per_kwh[j], 0.0);
      const double export_price =
          input.export_price_dkk_per_kwh.empty()
              ? 0.0
              : std::clamp(input.export_price_dkk_per_kwh[j], 0.0, import_price);
      price_.push_back((import_price - export_price) * step_h);
      electric_price_.push_back(export_price * step_h);
    }
    k0_ = hp.k0_w / 1000.0;
    c0_ = hp.c0_w / 1000.0;
    c1_ = hp.c1;
    c2_ = hp.c2_per_w * 1000.0;
    e_min_ = hp.electric_power_min_w / 1000.0;
    e_max_ = hp.electric_power_max_w / 1000.0;
    // Grid limits: P_e <= min(P_e,max, cap) per step; a lock or a cap below P_e,min fixes
    // the step off (FlexMpcInput::heat_pump_locked, electric_power_max_w).
    for (int j = 0; j < h_; ++j) {
      const double cap_kw = j < static_cast<int>(input.electric_power_max_w.size())
                                ? input.electric_power_max_w[j] / 1000.0
                                : kInf;
      step_e_max_.push_back(std::min(e_max_, cap_kw));
      off_.push_back(FlexStepForcedOff(house, input, j));
    }
    w_track_ = house.flex_mpc.tracking_weight_dkk_per_k2;
    w_terminal_ = house.flex_mpc.terminal_slack_weight_dkk_per_k2;
    if (fixed_schedule) fixed_ = *fixed_schedule;

    const Eigen::Matrix2d& a = model.a_d();
    const Eigen::Vector2d b = model.b_d() * 1000.0;  // K per kW
    const Eigen::Matrix2d& e = model.e_d();
    for (int j = 0; j < h_; ++j) {
      const Eigen::Vector2d d(input.solar_intensity[j], input.ambient_temperature_k[j]);
      Eigen::Vector2d rhs = e * d;
      if (j == 0) rhs += a * input.state_k;
      for (int i = 0; i < 2; ++i) {
        LinearRow row;
        row.terms.push_back({V(j, kTf + i), 1.0});
        if (j > 0) {
          row.terms.push_back({V(j - 1, kTf), -a(i, 0)});
          row.terms.push_back({V(j - 1, kTr), -a(i, 1)});
        }
        row.terms.push_back({V(j, kU), -b(i)});
        row.lower = row.upper = rhs(i);
        linear_.push_back(row);
      }
      linear_.push_back({{{V(j, kE), 1.0}, {V(j, kDelta), -e_min_}}, 0.0, kInf});  // eq. 9.23
      linear_.push_back({{{V(j, kE), -1.0}, {V(j, kDelta), step_e_max_[j]}}, 0.0, kInf});
      linear_.push_back({{{V(j, kU), 1.0}, {V(j, kDelta), -heat_min_kw_[j]}}, 0.0, kInf});
      linear_.push_back({{{V(j, kG), 1.0}, {V(j, kE), -1.0}},
                         -input.pv_power_w[j] / 1000.0,
                         kInf});  // eqs. 9.29-9.30
    }
    if (switching_rows) AddSwitchingRows(house, input.heat_pump_on_history);
  }

  int n() const { return kVarsPerStep * h_; }
  int m() const { return h_ + static_cast<int>(linear_.size()); }  // curve rows first
  int nnz_jac() const {
    int nnz = 3 * h_;
    for (const LinearRow& r : linear_) nnz += static_cast<int>(r.terms.size());
    return nnz;
  }
  int nnz_hess() const { return 2 * h_; }  // T_r and e diagonals
  bool IsLinearRow(int row) const { return row >= h_; }

  void Bounds(Number* x_l, Number* x_u, Number* g_l, Number* g_u) const {
    for (int j = 0; j < h_; ++j) {
      x_l[V(j, kU)] = 0.0;
      x_u[V(j, kU)] = kInf;
      x_l[V(j, kE)] = 0.0;
      x_u[V(j, kE)] = step_e_max_[j];
      x_l[V(j, kG)] = 0.0;
      x_u[V(j, kG)] = kInf;
      x_l[V(j, kDelta)] = 0.0;
      x_u[V(j, kDelta)] = 1.0;
      if (!fixed_.empty()) x_l[V(j, kDelta)] = x_u[V(j, kDelta)] = fixed_[j];
      if (j < static_cast<int>(input_.heat_pump_on_decided.size())) {
        x_l[V(j, kDelta)] = x_u[V(j, kDelta)] = input_.heat_pump_on_decided[j] ? 1.0 : 0.0;
      }
      if (off_[j]) x_u[V(j, kDelta)] = 0.0;
      if ((!fixed_.empty() && fixed_[j] == 0) || off_[j]) {
        x_u[V(j, kU)] = x_u[V(j, kE)] = x_u[V(j, kG)] = 0.0;
      }
      for (int v : {kTf, kTr}) {
        x_l[V(j, v)] = -kInf;
        x_u[V(j, v)] = kInf;
      }
      g_l[j] = 0.0;  // curve - u >= 0 (eq. 9.18 without the square root)
      g_u[j] = kInf;
    }
    for (size_t r = 0; r < linear_.size(); ++r) {
      g_l[h_ + r] = linear_[r].lower;
      g_u[h_ + r] = linear_[r].upper;
    }
  }

  void Start(Number* x) const {
    Eigen::Vector2d state = input_.state_k;
    for (int j = 0; j < h_; ++j) {
      const double delta = fixed_.empty() ? 0.5 : fixed_[j];
      x[V(j, kDelta)] = delta;
      x[V(j, kE)] = delta * 0.5 * (e_min_ + step_e_max_[j]);
      x[V(j, kU)] = delta * heat_min_kw_[j];
      x[V(j, kG)] = x[V(j, kE)];
      x[V(j, kTf)] = state(0);
      x[V(j, kTr)] = state(1);
    }
  }

  double Objective(const Number* x) const {
    double f = 0.0;
    for (int j = 0; j < h_; ++j) {
      const double err = x[V(j, kTr)] - input_.reference_k[j];
      f += w_track_ * err * err + price_[j] * x[V(j, kG)] + electric_price_[j] * x[V(j, kE)];
    }
    const double err = x[V(h_ - 1, kTr)] - input_.reference_k[h_ - 1];
    return f + w_terminal_ * err * err;
  }
  void Gradient(const Number* x, Number* g) const {
    std::fill(g, g + n(), 0.0);
    for (int j = 0; j < h_; ++j) {
      g[V(j, kTr)] = 2.0 * w_track_ * (x[V(j, kTr)] - input_.reference_k[j]);
      g[V(j, kG)] = price_[j];
      g[V(j, kE)] = electric_price_[j];
    }
    g[V(h_ - 1, kTr)] += 2.0 * w_terminal_ * (x[V(h_ - 1, kTr)] - input_.reference_k[h_ - 1]);
  }
  void Constraints(const Number* x, Number* g) const {
    for (int j = 0; j < h_; ++j) {
      const double e = x[V(j, kE)];
      g[j] =
          (k0_ + c0_ * cop_[j]) * x[V(j, kDelta)] + cop_[j] * (c1_ * e + c2_ * e * e) - x[V(j, kU)];
    }
    for (size_t r = 0; r < linear_.size(); ++r) {
      double v = 0.0;
      for (auto [var, coef] : linear_[r].terms) v += coef * x[var];
      g[h_ + r] = v;
    }
  }
  void JacobianStructure(Index* rows, Index* cols) const {
    int k = 0;
    for (int j = 0; j < h_; ++j) {
      for (int v : {kDelta, kE, kU}) {
        rows[k] = j;
        cols[k++] = V(j, v);
      }
    }
    for (size_t r = 0; r < linear_.size(); ++r) {
      for (auto [var, coef] : linear_[r].terms) {
        rows[k] = h_ + static_cast<int>(r);
        cols[k++] = var;
      }
    }
  }
  void JacobianValues(const Number* x, Number* values) const {
    int k = 0;
    for (int j = 0; j < h_; ++j) {
      values[k++] = k0_ + c0_ * cop_[j];
      values[k++] = cop_[j] * (c1_ + 2.0 * c2_ * x[V(j, kE)]);
      values[k++] = -1.0;
    }
    for (const LinearRow& r : linear_) {
      for (auto [var, coef] : r.terms) values[k++] = coef;
    }
  }
  void HessianStructure(Index* rows, Index* cols) const {
    for (int j = 0; j < h_; ++j) {
      rows[2 * j] = cols[2 * j] = V(j, kTr);
      rows[2 * j + 1] = cols[2 * j + 1] = V(j, kE);
    }
  }
  void HessianValues(Number obj_factor, const Number* lambda, Number* values) const {
    for (int j = 0; j < h_; ++j) {
      values[2 * j] = obj_factor * 2.0 * (w_track_ + (j == h_ - 1 ? w_terminal_ : 0.0));
      values[2 * j + 1] = lambda[j] * cop_[j] * 2.0 * c2_;
    }
  }

  void Keep(const Number* x, double objective) {
    result_.objective_dkk = objective;
    result_.schedule.assign(h_, 0);
    result_.heat_power_w.assign(h_, 0.0);
    for (int j = 0; j < h_; ++j) {
      result_.schedule[j] = x[V(j, kDelta)] > 0.5 ? 1 : 0;
      result_.heat_power_w[j] = x[V(j, kU)] * 1000.0;
    }
  }
  FlexReferenceResult& result() { return result_; }
  int horizon() const { return h_; }

 private:
  static int V(int step, int var) { return kVarsPerStep * step + var; }

  // eq. 9.24 generalised: a switch-off at t (delta_{t-1} = 1, delta_t = 0) forces
  // delta_{t+k} = 0 for k = 1..M-1, i.e. delta_{t+k} + delta_{t-1} - delta_t <= 1; its mirror
  // for the minimum on-time: delta_{t+k} - delta_t + delta_{t-1} >= 0 for k = 1..N-1.
  // History values enter as constants (TrailingRun), as FlexMpc documents.
  void AddSwitchingRows(const HouseConfig& house, const std::vector<bool>& history) {
    const double ts = house.flex_mpc.sample_time_s;
    const int off_steps =
        std::max(1, static_cast<int>(std::ceil(house.heat_pump.min_off_time_s / ts - 1e-9)));
    const int on_steps =
        std::max(1, static_cast<int>(std::ceil(house.heat_pump.min_on_time_s / ts - 1e-9)));
    const std::vector<int> past = TrailingRun(history);  // steps -P..-1
    const int p = static_cast<int>(past.size());
    // term: variable index or the constant value for t < 0
    auto add = [&](LinearRow& row, int t, double coef) {
      if (t >= 0) {
        row.terms.push_back({V(t, kDelta), coef});
      } else {
        row.lower -= coef * past[p + t];
        row.upper -= coef * past[p + t];
      }
    };
    for (int t = -p + 1; t < h_; ++t) {
      for (int k = 1; k < std::max(off_steps, on_steps); ++k) {
        if (t + k < 0 || t + k >= h_) continue;
        if (k < off_steps) {
          LinearRow row{{}, -kInf, 1.0};
          add(row, t + k, 1.0);
          add(row, t - 1, 1.0);
          add(row, t, -1.0);
          linear_.push_back(row);
        }
        if (k < on_steps) {
          LinearRow row{{}, 0.0, kInf};
          add(row, t + k, 1.0);
          add(row, t, -1.0);
          add(row, t - 1, 1.0);
          linear_.push_back(row);
        }
      }
    }
  }

  const FlexMpcInput& input_;
  int h_;
  std::vector<double> cop_, heat_min_kw_, price_, electric_price_, step_e_max_;
  std::vector<bool> off_;
  double k0_ = 0, c0_ = 0, c1_ = 0, c2_ = 0, e_min_ = 0, e_max_ = 0, w_track_ = 0, w_terminal_ = 0;
  std::vector<int8_t> fixed_;
  std::vector<LinearRow> linear_;
  FlexReferenceResult result_;
};

class FlexTnlp : public Ipopt::TNLP {
 public:
  explicit FlexTnlp(FlexNlp* nlp) : nlp_(nlp) {}
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = nlp_->n();
    m = nlp_->m();
    nnz_jac_g = nlp_->nnz_jac();
    nnz_h_lag = nlp_->nnz_hess();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    nlp_->Bounds(x_l, x_u, g_l, g_u);
    return true;
  }
  bool get_starting_point(Index, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    nlp_->Start(x);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = nlp_->Objective(x);
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    nlp_->Gradient(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    nlp_->Constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      nlp_->JacobianStructure(rows, cols);
    } else {
      nlp_->JacobianValues(x, values);
    }
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      nlp_->HessianStructure(rows, cols);
    } else {
      nlp_->HessianValues(obj_factor, lambda, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    nlp_->Keep(x, obj);
    nlp_->result().optimal = status == Ipopt::SUCCESS;
  }

 private:
  FlexNlp* nlp_;
};

class FlexTminlp : public Bonmin::TMINLP {
 public:
  explicit FlexTminlp(FlexNlp* nlp) : nlp_(nlp), tnlp_(nlp) {}
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    Ipopt::TNLP::IndexStyleEnum& index_style) override {
    return tnlp_.get_nlp_info(n, m, nnz_jac_g, nnz_h_lag, index_style);
  }
  bool get_variables_types(Index n, VariableType* types) override {
    for (Index i = 0; i < n; ++i) types[i] = (i % kVarsPerStep == kDelta) ? BINARY : CONTINUOUS;
    return true;
  }
  bool get_variables_linearity(Index n, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < n; ++i) {
      types[i] = (i % kVarsPerStep == kE || i % kVarsPerStep == kTr) ? Ipopt::TNLP::NON_LINEAR
                                                                     : Ipopt::TNLP::LINEAR;
    }
    return true;
  }
  bool get_constraints_linearity(Index m, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < m; ++i) {
      types[i] = nlp_->IsLinearRow(i) ? Ipopt::TNLP::LINEAR : Ipopt::TNLP::NON_LINEAR;
    }
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    return tnlp_.get_bounds_info(n, x_l, x_u, m, g_l, g_u);
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u,
                          Index m, bool init_lambda, Number* lambda) override {
    return tnlp_.get_starting_point(n, init_x, x, init_z, z_l, z_u, m, init_lambda, lambda);
  }
  bool eval_f(Index n, const Number* x, bool new_x, Number& f) override {
    return tnlp_.eval_f(n, x, new_x, f);
  }
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* g) override {
    return tnlp_.eval_grad_f(n, x, new_x, g);
  }
  bool eval_g(Index n, const Number* x, bool new_x, Index m, Number* g) override {
    return tnlp_.eval_g(n, x, new_x, m, g);
  }
  bool eval_jac_g(Index n, const Number* x, bool new_x, Index m, Index nele, Index* rows,
                  Index* cols, Number* values) override {
    return tnlp_.eval_jac_g(n, x, new_x, m, nele, rows, cols, values);
  }
  bool eval_h(Index n, const Number* x, bool new_x, Number obj_factor, Index m,
              const Number* lambda, bool new_lambda, Index nele, Index* rows, Index* cols,
              Number* values) override {
    return tnlp_.eval_h(n, x, new_x, obj_factor, m, lambda, new_lambda, nele, rows, cols, values);
  }
  void finalize_solution(Bonmin::TMINLP::SolverReturn status, Index, const Number* x,
                         Number obj) override {
    if (x != nullptr) nlp_->Keep(x, obj);
    nlp_->result().optimal = status == Bonmin::TMINLP::SUCCESS;
  }
  const BranchingInfo* branchingInfo() const override { return nullptr; }
  const SosInfo* sosConstraints() const override { return nullptr; }

 private:
  FlexNlp* nlp_;
  FlexTnlp tnlp_;
};

Status CheckInput(const HouseConfig& house, const FlexMpcInput& input) {
  const size_t h = static_cast<size_t>(house.flex_mpc.horizon_steps);
  if (input.ambient_temperature_k.size() != h || input.solar_intensity.size() != h ||
      input.price_dkk_per_kwh.size() != h || input.pv_power_w.size() != h ||
      input.reference_k.size() != h) {
    return InvalidArgument("every forecast must have flex_mpc.horizon_steps entries");
  }
  if ((!input.heat_pump_locked.empty() && input.heat_pump_locked.size() != h) ||
      (!input.electric_power_max_w.empty() && input.electric_power_max_w.size() != h)) {
    return InvalidArgument("grid limits must be empty or have flex_mpc.horizon_steps entries");
  }
  for (double cap : input.electric_power_max_w) {
    if (std::isnan(cap) || cap < 0.0) return InvalidArgument("electric_power_max_w must be >= 0");
  }
  return Status::Ok();
}

// One Ipopt solve; the caller holds IpoptProcessMutex().
StatusOr<FlexReferenceResult> SolveScheduleLocked(const HouseConfig& house,
                                                  const SingleZoneModel& model,
                                                  const FlexMpcInput& input,
                                                  const std::vector<int8_t>& schedule) {
  FlexNlp nlp(house, model, input, &schedule, false);
  try {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetNumericValue("tol", 1e-10);
    app->Options()->SetIntegerValue("max_iter", 1000);
    app->Options()->SetStringValue("mu_strategy", "adaptive");
    if (app->Initialize() != Ipopt::Solve_Succeeded) return Internal("Ipopt did not initialise");
    Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new FlexTnlp(&nlp);
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
    if (status != Ipopt::Solve_Succeeded && status != Ipopt::Solved_To_Acceptable_Level) {
      return Internal("Ipopt failed on a fixed schedule, status " + std::to_string(status));
    }
  } catch (const std::exception& e) {
    return Internal(std::string("Ipopt threw: ") + e.what());
  } catch (...) {
    return Internal("Ipopt threw an unknown exception");
  }
  nlp.result().schedule = schedule;
  nlp.result().schedules_solved = 1;
  return nlp.result();
}

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

bool FlexStepForcedOff(const HouseConfig& house, const FlexMpcInput& input, int step) {
  const bool locked =
      step < static_cast<int>(input.heat_pump_locked.size()) && input.heat_pump_locked[step];
  const bool capped_off = step < static_cast<int>(input.electric_power_max_w.size()) &&
                          input.electric_power_max_w[step] < house.heat_pump.electric_power_min_w;
  return locked || capped_off;
}

bool FlexScheduleRespectsRules(const HouseConfig& house, const std::vector<bool>& history,
                               const std::vector<int8_t>& schedule,
                               const std::vector<bool>& decided) {
  for (size_t j = 0; j < decided.size() && j < schedule.size(); ++j) {
    if (schedule[j] != (decided[j] ? 1 : 0)) return false;
  }
  const double ts = house.flex_mpc.sample_time_s;
  const int off_steps =
      std::max(1, static_cast<int>(std::ceil(house.heat_pump.min_off_time_s / ts - 1e-9)));
  const int on_steps =
      std::max(1, static_cast<int>(std::ceil(house.heat_pump.min_on_time_s / ts - 1e-9)));
  std::vector<int> all = TrailingRun(history);
  const int p = static_cast<int>(all.size());
  for (int8_t v : schedule) all.push_back(v);
  for (int t = 1; t < static_cast<int>(all.size()); ++t) {
    const bool off_switch = all[t - 1] == 1 && all[t] == 0;
    const bool on_switch = all[t - 1] == 0 && all[t] == 1;
    for (int k = 1; t + k < static_cast<int>(all.size()); ++k) {
      if (t + k < p) continue;  // only the planned steps can break a rule
      if (off_switch && k < off_steps && all[t + k] != 0) return false;
      if (on_switch && k < on_steps && all[t + k] != 1) return false;
    }
  }
  return true;
}

StatusOr<FlexReferenceResult> SolveFlexScheduleWithIpopt(const HouseConfig& house,
                                                         const FlexMpcInput& input,
                                                         const std::vector<int8_t>& schedule) {
  if (Status s = CheckInput(house, input); !s.ok()) return s;
  StatusOr<SingleZoneModel> model =
      SingleZoneModel::Create(house.single_zone, house.flex_mpc.sample_time_s);
  if (!model.ok()) return model.status();
  const auto start = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(IpoptProcessMutex());
  StatusOr<FlexReferenceResult> r = SolveScheduleLocked(house, *model, input, schedule);
  if (r.ok()) r->solve_time_ms = MsSince(start);
  return r;
}

StatusOr<FlexReferenceResult> SolveFlexByEnumeration(const HouseConfig& house,
                                                     const FlexMpcInput& input) {
  if (Status s = CheckInput(house, input); !s.ok()) return s;
  const int h = house.flex_mpc.horizon_steps;
  if (h > 16) return InvalidArgument("enumeration is limited to 16 steps (2^H schedules)");
  StatusOr<SingleZoneModel> model =
      SingleZoneModel::Create(house.single_zone, house.flex_mpc.sample_time_s);
  if (!model.ok()) return model.status();
  const auto start = std::chrono::steady_clock::now();
  FlexReferenceResult best;
  best.objective_dkk = std::numeric_limits<double>::infinity();
  std::lock_guard<std::mutex> lock(IpoptProcessMutex());
  for (uint32_t pattern = 0; pattern < (1u << h); ++pattern) {
    std::vector<int8_t> schedule(h);
    for (int j = 0; j < h; ++j) schedule[j] = (pattern >> j) & 1u;
    if (!FlexScheduleRespectsRules(house, input.heat_pump_on_history, schedule,
                                   input.heat_pump_on_decided)) {
      continue;
    }
    bool on_when_forced_off = false;
    for (int j = 0; j < h; ++j) {
      on_when_forced_off =
          on_when_forced_off || (schedule[j] == 1 && FlexStepForcedOff(house, input, j));
    }
    if (on_when_forced_off) continue;
    StatusOr<FlexReferenceResult> r = SolveScheduleLocked(house, *model, input, schedule);
    if (!r.ok()) return r.status();
    // The start cost (flex_mpc.start_cost_dkk) is a constant of the schedule.
    const bool on_before = !input.heat_pump_on_history.empty() && input.heat_pump_on_history.back();
    r->objective_dkk += house.flex_mpc.start_cost_dkk * CountHeatPumpStarts(on_before, schedule);
    ++best.schedules_solved;
    if (r->objective_dkk < best.objective_dkk) {
      const int solved = best.schedules_solved;
      best = *r;
      best.schedules_solved = solved;
    }
  }
  best.optimal = best.schedules_solved > 0;
  best.solve_time_ms = MsSince(start);
  return best;
}

StatusOr<FlexReferenceResult> SolveFlexWithBonmin(const HouseConfig& house,
                                                  const FlexMpcInput& input, double time_limit_s) {
  if (Status s = CheckInput(house, input); !s.ok()) return s;
  StatusOr<SingleZoneModel> model =
      SingleZoneModel::Create(house.single_zone, house.flex_mpc.sample_time_s);
  if (!model.ok()) return model.status();
  const auto start = std::chrono::steady_clock::now();
  FlexNlp nlp(house, *model, input, nullptr, true);
  std::lock_guard<std::mutex> lock(IpoptProcessMutex());
  try {
    Ipopt::SmartPtr<Bonmin::TMINLP> tminlp = new FlexTminlp(&nlp);
    Bonmin::BonminSetup bonmin;
    ConfigureReferenceBonminBb(&bonmin, time_limit_s, 1e-6);  // gap below the tests' 1e-6
    bonmin.initialize(tminlp);
    Bonmin::Bab bb;
    bb(bonmin);
    if (bb.bestSolution() == nullptr) return Unavailable("Bonmin found no solution in time");
    nlp.Keep(bb.bestSolution(), bb.bestObj());
    nlp.result().optimal = bb.mipStatus() == Bonmin::Bab::FeasibleOptimal;
  } catch (const std::exception& e) {
    return Internal(std::string("Bonmin threw: ") + e.what());
  } catch (...) {
    return Internal("Bonmin threw an exception");
  }
  nlp.result().solve_time_ms = MsSince(start);
  return nlp.result();
}

}  // namespace heatmpc
