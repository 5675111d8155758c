#pragma once
// The single-zone fit behind Identify (thesis section 4.2; identification.h,
// SingleZoneIdentification): the data reduced to the lumped model's signals, the
// simulation-error problem on them, its validation, and the fit-validate-decide step.
// Private to core/identification.

#include <Eigen/Dense>
#include <optional>
#include <vector>

#include "core/common/status.h"
#include "core/house/house.h"
#include "core/identification/identification.h"
#include "core/identification/internal/grey_box_fit.h"
#include "core/model/multizone_model.h"

namespace heatmpc::identification_internal {

// The single-zone model's view of the data, one entry per sample.
struct SingleZoneSeries {
  double sample_time_s = 900.0;
  std::vector<int64_t> time_s;
  // Area-weighted mean room temperature (eq. 4.10) over the rooms measured, nullopt when
  // they cover less than the options' single_zone_min_area_fraction of the floor area.
  std::vector<std::optional<double>> mean_room_k;
  std::vector<double> heat_w;  // P_h over the sample (eq. 4.9), W
  std::vector<Disturbance> disturbance;
  std::vector<double> gains_w;  // the rooms' daily gains summed (HouseConfig::TotalDailyGainW)
  int measured_heat = 0;        // samples whose heat_w is measured
};

// P_h is the sample's heat_w where given; else, with the heat pump on, the heat into the
// floors (eq. 3.17) at the EKF estimates of `house` (the model the data were collected
// with), as ControlLoop feeds its KF; else 0. Negative heat is taken as 0, as the control
// loop does (the lumped model has no cooling input). The daily gains are gains_house's.
StatusOr<SingleZoneSeries> BuildSingleZoneSeries(const HouseConfig& house,
                                                 const HouseConfig& gains_house,
                                                 const IdentificationData& data,
                                                 const IdentificationOptions& options);

// theta: ln(value / prior) of the single-zone section's fields (a zero solar gain stays
// zero), then the initial floor temperature's offset from the first mean, K.
class SingleZoneProblem : public LeastSquaresProblem {
 public:
  SingleZoneProblem(const SingleZoneConfig& prior, const SingleZoneSeries& series, int fit_end,
                    const IdentificationOptions& options);
  const std::vector<FreeParameter>& parameters() const override { return parameters_; }
  bool Residuals(const Eigen::VectorXd& theta, Eigen::VectorXd* r) const override;
  SingleZoneConfig ConfigFor(const Eigen::VectorXd& theta) const;
  int data_residuals() const { return data_residuals_; }
  int measured_count() const { return measured_count_; }

 private:
  SingleZoneConfig prior_;
  const SingleZoneSeries& series_;
  int fit_end_ = 0;
  double measurement_std_k_ = 0.0;
  int data_residuals_ = 0, measured_count_ = 0;
  double room_initial_k_ = 0.0;
  std::vector<FreeParameter> parameters_;
};

// Open-loop prediction RMS of the mean room temperature per horizon over origins in
// [from, end), K (NaN where never measured): a KF of `config` with the validation tuning
// (PredictionOptions) runs over every sample before each origin. counts, if given, gets the
// compared predictions at the last horizon.
StatusOr<std::vector<double>> SingleZonePredictionRmsK(const HouseConfig& house,
                                                       const SingleZoneConfig& config,
                                                       const SingleZoneSeries& series, int from,
                                                       const PredictionOptions& options,
                                                       int* count);

// Fits, validates and decides the single-zone model (result->single_zone); an accepted fit
// replaces result->house.single_zone. Errors only for what Identify would also reject.
Status FitSingleZone(const HouseConfig& house, const IdentificationData& data, int fit_end,
                     const IdentificationOptions& options, IdentificationResult* result);

}  // namespace heatmpc::identification_internal
