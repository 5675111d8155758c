#pragma once
// Grey-box identification of the multi-zone model (thesis section 3.6, eqs. 3.35-3.40):
// learn the house's RC parameters from its own history and adopt them only when they
// predict better.
//
// Data: 15-minute samples of room temperatures (each room optional per sample), outdoor
// temperature, irradiance, supply temperature, valves and whether the heat pump delivered
// heat. Fit: per room C_f, C_r, s, U_f, U_a, b and every inner wall's U_w, as log factors
// on the current house's values (positive by construction, bounded), with a Gaussian
// prior towards the current values so that what the data do not determine stays put.
// Criterion: the multi-step (open-loop simulation) error of the room temperatures over the
// fit window (eq. 3.39), the initial floor temperatures estimated as extra parameters.
// Solver: Levenberg-Marquardt on the residual vector with a forward-difference Jacobian
// (docs/identification.md says why and what it costs).
// Validation: the last holdout_s of the data are not fitted; on them the EKF-initialised
// open-loop predictions 1, 6 and 24 h ahead of the old and the new model are compared per
// room, and the fit is accepted only when no room predicts worse at 24 h and the mean
// over rooms improves by at least min_total_improvement_fraction.
// Return factors a_i (section 3.6.6, eqs. 3.48-3.51): when the samples carry the heat,
// fitted afterwards by linear least squares on the fitted model's EKF floor estimates.
// The single-zone model (thesis section 4.2), when fit_single_zone: its five parameters
// fitted the same way to the area-weighted mean room temperature (eq. 4.10) with its own
// validation and verdict (SingleZoneIdentification).
//
// Thread-safety: free functions on plain values; call from any thread.

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/common/problems.h"
#include "core/common/status.h"
#include "core/house/house.h"

namespace heatmpc {

// One sample; inputs are held over the sample that starts at time_s (zero-order hold, as
// the model of eq. 3.26 assumes); room temperatures are the values at time_s.
struct IdentificationSample {
  int64_t time_s = 0;
  std::vector<std::optional<double>> room_temperature_k;  // N entries; nullopt: missing
  double outdoor_temperature_k = 0.0;                     // T_a (eq. 3.10)
  double solar_irradiance_w_m2 = 0.0;                     // G; I_s = G / full scale
  double supply_temperature_k = 0.0;                      // T_out (eq. 3.17), period mean
  std::vector<bool> valves_open;                          // N entries
  bool heat_pump_on = false;  // the heat pump heated the water: else q = 0 in eq. 3.17
  // Heat the heat pump delivered over the sample, P_h of eq. 3.34, W; nullopt: not measured
  // (then the return factors are not fitted).
  std::optional<double> heat_w;
  // The compressor's electric power over the sample, W, when the house reports it and the
  // compressor ran the whole sample (a partial sample's means do not follow eq. 4.18, which
  // is nonlinear in P_e); nullopt otherwise. With heat_w it gives the COP factor.
  std::optional<double> electric_w;
};

struct IdentificationData {
  std::vector<std::string> room_ids;  // in the house's room order
  double sample_time_s = 900.0;
  std::vector<IdentificationSample> samples;  // equally spaced by sample_time_s
  std::string source;                         // where the data came from, for the record
};

// How the validation initialises each prediction: an EKF (chapter 6) runs over the data
// before the origin with this tuning, not the house's own (Q = R = I there is meant for
// control, and smooths the unmeasured floor states so much that the filter, not the model,
// would decide the 24 h error).
struct PredictionOptions {
  std::vector<double> horizons_h = {1.0, 6.0, 24.0};  // validation horizons, h
  int origin_stride = 4;                              // origins every this many samples (1 h)
  double measurement_variance_k2 = 0.01;              // R: sensors of about 0.1 K
  double floor_process_variance_k2 = 1e-4;            // Q, floor states, per sample
  double room_process_variance_k2 = 1e-3;             // Q, room states, per sample
  // Offset-free heat disturbances (docs/models.md), W^2 per sample; 0: the model alone
  // predicts, so the figures judge the model and not the disturbance estimate.
  double heat_disturbance_variance_w2 = 0.0;
};

struct IdentificationOptions {
  double holdout_s = 3 * 86400.0;       // the last part of the data, not fitted: validation
  double min_fit_s = 2 * 86400.0;       // less fit data than this is an error
  double measurement_std_k = 0.2;       // scales the simulation error (noise plus mismatch)
  double prior_log_std = 0.5;           // prior on ln(value / current): factor e^0.5 = 1.65
  double max_log_factor = 2.302585093;  // bounds: value within current x/ 10 (ln 10)
  double floor_initial_std_k = 5.0;     // weak prior of the initial floor temperatures
  int max_iterations = 40;              // Levenberg-Marquardt iterations per stage
  double relative_tolerance = 1e-5;     // stop when the cost falls by less than this share
  // Staged start (thesis section 3.6.3): first the room parameters with the inner walls at
  // their current values, then everything.
  bool staged = true;
  // A room whose valve was open with the heat pump running in fewer than this share of the
  // fit samples keeps its floor parameters (C_f, U_f, b): the data cannot tell what heat
  // into that floor does (IdentificationResult::held_parameters says which).
  double min_heated_fraction = 0.02;
  PredictionOptions prediction;
  // Return factors a_i (section 3.6.6), fitted after the dynamic parameters when the data
  // carry the heat: the heat residual's scale, W, and the prior std of each a_i.
  bool fit_return_factors = true;
  double heat_std_w = 200.0;
  double return_factor_prior_std = 0.05;
  // The daily internal-gains profile (RoomConfig::daily_gains_w, docs/models.md): 24 hourly
  // heat inputs per room into the air, fitted with the other parameters (a routine of
  // cooking and occupancy no RC parameter can predict), with a Gaussian prior of this std
  // towards the current profile (zeros when none), W, and bounded by +- daily_gains_max_w.
  bool fit_daily_gains = false;
  double daily_gains_prior_std_w = 300.0;
  double daily_gains_max_w = 3000.0;
  // Acceptance: the mean over rooms of the last horizon's RMS must fall by this share...
  double min_total_improvement_fraction = 0.05;
  // ...and no room's last-horizon RMS may rise by more than this, K (noise allowance).
  double room_tolerance_k = 0.005;
  // The single-zone model (thesis section 4.2; docs/identification.md): fitted after the
  // multi-zone one, validated on the same holdout by the same rule on the mean room
  // temperature (its last-horizon RMS no worse by room_tolerance_k and better by
  // min_total_improvement_fraction). A sample's mean counts only when the rooms measured
  // in it cover at least single_zone_min_area_fraction of the floor area (the mean of a
  // subset of rooms is another quantity). Off by default: on the twin's closed loop the
  // flex MPC with an accepted single-zone fit kept rooms colder than with the default
  // section (docs/identification.md, "The single-zone model"), so it is not yet safe to adopt.
  bool fit_single_zone = false;
  double single_zone_min_area_fraction = 0.9;

  // Time budget and cancellation (docs/identification.md, "Time budget and cancellation").
  // Both are checked by the Levenberg-Marquardt loop between iterations and every few
  // simulations of its Jacobian, so either takes effect within milliseconds.
  // max_wall_s: wall-clock seconds for the fit, counted from the call (0: none). When it
  // is reached the fit keeps the best point so far, is validated like any fit and is
  // returned rejected ("rejected: time budget of N s reached after K iterations; ...",
  // fit.budget_reached), never accepted: an unfinished fit is not adopted.
  double max_wall_s = 0.0;
  // should_stop: when it returns true, Identify returns kUnavailable with reason
  // "cancelled" and no result (nothing to store). Called on the fitting thread; may be
  // empty.
  std::function<bool()> should_stop;

  // Every problem, each naming its field (the option's name) and the rule; empty: valid.
  FieldProblems Validate() const;
};

// One fitted parameter, named by its house-file JSON pointer.
struct IdentifiedParameter {
  std::string path;  // e.g. "/rooms/3/floor_capacity_j_per_k", "/inner_walls/4/conductance_w_per_k"
  double old_value = 0.0;
  double new_value = 0.0;
  // Standard error from the Gauss-Newton curvature J^T J at the optimum (same unit as the
  // value; NaN when singular). Optimistic: simulation errors are serially correlated.
  double std_error = 0.0;
};

// Open-loop prediction RMS of one room at each horizon, K.
struct RoomPredictionRms {
  std::string room_id;
  std::vector<double> old_rms_k;  // one per horizon
  std::vector<double> new_rms_k;
  int predictions = 0;  // origin-horizon pairs compared at the last horizon
};

struct IdentificationFit {
  int iterations = 0;
  int simulations = 0;        // model simulations over the window (cost and Jacobian)
  double initial_cost = 0.0;  // 0.5 |r|^2 with the prior terms
  double final_cost = 0.0;
  double fit_rms_old_k = 0.0;  // simulation RMS over the fit window, all rooms
  double fit_rms_new_k = 0.0;
  double wall_s = 0.0;
  bool converged = false;       // tolerance reached (else the iteration limit)
  bool budget_reached = false;  // stopped by IdentificationOptions::max_wall_s
};

// The single-zone fit (thesis section 4.2): C-bar_f, C-bar_r, s-bar, U-bar_f, U-bar_a of the
// house's single_zone section, fitted to the area-weighted mean room temperature (eq. 4.10,
// as the KF of chapter 7 sees it) with P_h (eq. 4.9) the measured heat where the samples
// carry it, else the heat into the floors (eq. 3.17) of the prior house's EKF estimates,
// as the control loop feeds its KF. Accepted: the result house carries the new section;
// rejected or not fitted: the prior's.
struct SingleZoneIdentification {
  bool fitted = false;  // false: not attempted (option off) or the data cannot say (reason)
  std::vector<IdentifiedParameter> parameters;  // "/single_zone/..."
  int fit_samples = 0;                          // fit-window samples with a mean room temperature
  int measured_heat_samples = 0;  // samples whose P_h is measured (else from the model)
  // 1, 6, 24 h-ahead RMS of the mean room temperature on the holdout, old and new
  // (IdentificationResult::horizons_h), K; NaN where not measured.
  std::vector<double> old_rms_k, new_rms_k;
  int predictions = 0;  // compared at the last horizon
  IdentificationFit fit;
  bool accepted = false;
  std::string reason;
};

// Everything a model-version store needs: the parameters (the fitted house), where they
// came from, how they validate and whether they were adopted.
struct IdentificationResult {
  HouseConfig house;  // the prior house with the fitted values
  std::vector<IdentifiedParameter> parameters;
  // Parameters not fitted because the data cannot determine them, each "path: why".
  std::vector<std::string> held_parameters;
  // Origin: the data window.
  std::string source;
  int64_t first_time_s = 0, holdout_start_s = 0, end_time_s = 0;
  int fit_samples = 0, holdout_samples = 0;
  // Validation.
  std::vector<double> horizons_h;
  std::vector<RoomPredictionRms> rooms;
  double old_total_rms_k = 0.0;  // mean over rooms at the last horizon
  double new_total_rms_k = 0.0;
  // The heat model (eq. 3.34) on the heated holdout samples with measured heat, W (NaN
  // when none): reported, not part of the acceptance rule.
  int heat_samples = 0;
  double heat_rms_old_w = 0.0;
  double heat_rms_new_w = 0.0;
  // The heat pump curve's scale (thesis eq. 4.18): the least-squares factor f in
  // P_h,measured = f P_h(P_e, COP_carnot(T_out, T_a)) over the fit window's samples with
  // heat_w and electric_w, its standard error, and the curve's RMS on the holdout's samples
  // before (f = 1) and after, W. NaN and 0 samples when no sample reports both. Reported,
  // not applied to the house (its heat_pump section is left as it is).
  int cop_samples = 0;
  double cop_factor = NAN, cop_factor_std = NAN;
  double cop_rms_old_w = NAN, cop_rms_new_w = NAN;
  // Measured against predicted on the held-out days, per room (docs/identification.md,
  // "Measured against predicted"): from each origin (the holdout's start and every
  // holdout_origin_every_s after it, the longest horizon: 24 h) the old and the new house
  // predict open loop from the validation filter's estimate, as for the 24 h figure; one
  // value per holdout sample, at holdout_start_s + k * holdout_sample_time_s, K (measured
  // NaN where the room was not measured).
  struct RoomHoldoutSeries {
    std::string room_id;
    std::vector<double> measured_k, old_k, new_k;  // holdout_samples entries each
  };
  std::vector<RoomHoldoutSeries> holdout_series;
  double holdout_sample_time_s = 0.0;
  double holdout_origin_every_s = 0.0;
  IdentificationFit fit;
  // The version's verdict is the multi-zone one; an accepted version carries the fitted
  // single-zone section only when single_zone.accepted too.
  bool accepted = false;
  std::string reason;  // why accepted or rejected
  SingleZoneIdentification single_zone;
};

// Checks sizes, spacing, finiteness and that the data can say anything at all; the error
// names the sample and field, or the room. Called by Identify.
Status CheckIdentificationData(const HouseConfig& house, const IdentificationData& data,
                               const IdentificationOptions& options);

// Fits, validates and decides. Errors: invalid options or data (kInvalidArgument), a house
// the model rejects (kInvalidArgument). A fit that does not predict better is not an
// error: it is returned with accepted = false and the reason.
StatusOr<IdentificationResult> Identify(const HouseConfig& house, const IdentificationData& data,
                                        const IdentificationOptions& options);

// Open-loop prediction RMS per room and horizon of one house over samples [from, end), K
// (NaN where a room has no measurement at that horizon): an EKF of the house's model with
// the options' tuning runs over all samples before each origin; from every
// origin_stride-th origin the model predicts ahead, heat disturbances (if any) held.
// counts, if given, gets the compared predictions per room at the last horizon.
StatusOr<std::vector<std::vector<double>>> PredictionRmsK(const HouseConfig& house,
                                                          const IdentificationData& data, int from,
                                                          const PredictionOptions& options,
                                                          std::vector<int>* counts);

}  // namespace heatmpc
