#pragma once
// Limits and settings of the service (ServerConfig in STYLE.md terms). Every field has its
// default, unit and trade-off beside it; Validate() names the field that breaks a rule.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "api/validation.h"

namespace heatmpc::api {

struct ServiceOptions {
  // Largest request body accepted, bytes; larger is 413. 1 MiB holds about 3000 samples.
  size_t max_body_bytes = 1 << 20;
  // Samples in one POST .../measurements; more is 413 (bounds the work one request does).
  size_t max_samples_per_request = 1000;
  // Points in one forecast PUT; more is 413. 2000 is 20 days of 15-minute points.
  size_t max_forecast_points = 2000;
  // A sample or step time later than wall clock + this is 422 ("far in the future"), s.
  // Simulations may run in the past (2021) but never ahead of the real clock.
  int64_t max_future_s = 2 * 86400;
  // Forecast points may reach this far beyond wall clock + max_future_s, s.
  int64_t max_forecast_ahead_s = 14 * 86400;
  // Data older than the house's last control step minus this is 422 ("before the stored
  // horizon"): late data is welcome, archaeology is not, s.
  int64_t max_backfill_s = 7 * 86400;
  // KPIs: the comfort band is reference +- this; discomfort integrates deviations outside, K.
  double comfort_band_k = 1.0;
  // Threads that run control steps (solver work); the HTTP threads only wait on them.
  int step_workers = 2;
  // Bearer token required for writes (POST, PUT, DELETE). Empty refuses every write.
  std::string write_token;
  // Bearer token required for reads when non-empty (the write token is accepted too).
  std::string read_token;
  // Folder of the dashboard (index.html and files served under /static/); may not exist.
  std::string web_static_dir;
  // The dashboard's chart library as npm installs it (node_modules/uplot/dist), served
  // under /vendor/uplot/; may not exist (the page then says its charts cannot draw).
  std::string vendor_uplot_dir;
  std::string version = "0";
  InputRanges ranges;
  // Wall clock, seconds since the epoch; injectable for tests.
  std::function<int64_t()> now_s;
  // Where the service reports what an operator must see (a control step that threw);
  // the server logs it. May be empty.
  std::function<void(const std::string& message)> log_error;

  // Empty when valid, else "field: rule".
  std::string Validate() const;
};

}  // namespace heatmpc::api
