#pragma once
// Kalman filter on the single-zone model (thesis chapter 7, eqs. 7.5-7.8): estimates the
// house's mean floor and room temperature every hour from the area-weighted mean room
// temperature (eq. 7.4) and the heat delivered, P_h = c q_tot (T_out - T_in) (eq. 7.3).
//
// Thread-safety: the filter is immutable; each EstimatorState is used by one thread at a time.

#include <Eigen/Dense>
#include <optional>
#include <vector>

#include "core/common/status.h"
#include "core/estimation/estimator_state.h"
#include "core/house/house.h"
#include "core/model/single_zone_model.h"

namespace heatmpc {

// eq. 7.3: heat delivered to the water, W.
double HeatPowerFromWaterW(double specific_heat_j_per_kg_k, double total_flow_kg_per_s,
                           double supply_temperature_k, double return_temperature_k);

// eq. 7.4: area-weighted mean of the rooms present; the weights of missing rooms are left
// out and the rest renormalised. nullopt when no room is present or a value is non-finite.
std::optional<double> AreaWeightedMeanK(const Eigen::VectorXd& temperature_k,
                                        const std::vector<bool>& present,
                                        const Eigen::VectorXd& area_weights);

class SingleZoneKf {
 public:
  // Builds the model at house.kf.sample_time_s.
  static StatusOr<SingleZoneKf> Create(const HouseConfig& house);

  const SingleZoneModel& model() const { return model_; }
  // [T_f; T_r], plus the heat disturbance w (W into the air, a random walk) when the
  // house's kf section sets heat_disturbance_variance_w2 > 0 (offset-free, as MultiZoneEkf).
  int state_count() const;
  EstimatorState InitialState(int64_t time_s) const;
  double HeatDisturbanceW(const EstimatorState& state) const;
  // Extends a 2-state estimate stored before disturbances were estimated.
  bool Upgrade(EstimatorState* state) const;

  // eq. 7.7 with y = the mean room temperature, K.
  Status Correct(double mean_room_temperature_k, EstimatorState* state,
                 double* innovation_k = nullptr) const;
  // eq. 7.8 over one sample; advances state->time_s.
  Status Predict(double heat_power_w, const Disturbance& disturbance, EstimatorState* state) const;

 private:
  SingleZoneKf(SingleZoneModel model, const EstimatorConfig& config)
      : model_(std::move(model)), config_(config) {}
  Status CheckState(const EstimatorState& state) const;
  SingleZoneModel model_;
  EstimatorConfig config_;
  // The rooms' daily gains summed per UTC hour (HouseConfig::TotalDailyGainW), W.
  bool has_daily_gains_ = false;
  std::vector<double> daily_gains_w_;
};

}  // namespace heatmpc
