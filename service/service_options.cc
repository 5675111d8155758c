#include "service/service_options.h"

#include <cmath>

namespace heatmpc::service {

FieldProblems ServiceOptions::Validate() const {
  FieldProblems problems;
  if (max_samples_per_request < 1)
    problems.push_back({"max_samples_per_request", "must be at least 1"});
  if (max_forecast_points < 1) problems.push_back({"max_forecast_points", "must be at least 1"});
  if (max_future_s < 0) problems.push_back({"max_future_s", "must not be negative"});
  if (max_backfill_s < 0) problems.push_back({"max_backfill_s", "must not be negative"});
  if (retention_s < 86400) problems.push_back({"retention_s", "must be at least a day"});
  if (full_points_s < 86400) problems.push_back({"full_points_s", "must be at least a day"});
  if (full_snapshots_s < 0) problems.push_back({"full_snapshots_s", "must not be negative"});
  if (retention_interval_s < 1) problems.push_back({"retention_interval_s", "must be at least 1"});
  if (!(comfort_band_k >= 0.0)) problems.push_back({"comfort_band_k", "must not be negative"});
  if (step_workers < 1) problems.push_back({"step_workers", "must be at least 1"});
  if (max_queued_steps < 0) problems.push_back({"max_queued_steps", "must not be negative"});
  if (overload_retry_after_s < 1)
    problems.push_back({"overload_retry_after_s", "must be at least 1"});
  if (!now_s) problems.push_back({"now_s", "a clock is required"});
  if (new_house_mode != "shadow" && new_house_mode != "active") {
    problems.push_back({"new_house_mode", "must be shadow or active"});
  }
  if (identify_at_minute < -1 || identify_at_minute >= 24 * 60) {
    problems.push_back({"identify_at_minute", "must be -1 (off) or 0-1439"});
  }
  if (identify_days < 1) problems.push_back({"identify_days", "must be at least 1"});
  if (!(identify_holdout_days > 1.0))
    problems.push_back({"identify_holdout_days", "must be more than 1 day"});
  if (identify_max_iterations < 1)
    problems.push_back({"identify_max_iterations", "must be at least 1"});
  if (!(std::isfinite(identify_time_budget_s) && identify_time_budget_s >= 0.0)) {
    problems.push_back(
        {"identify_time_budget_s", "must be a finite number of seconds >= 0 (0: none)"});
  }
  return problems;
}

}  // namespace heatmpc::service
