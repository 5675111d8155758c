#pragma once
// Policy and limits of the service (ServerConfig in STYLE.md terms), independent of HTTP.
// Every field has its default, unit and trade-off beside it; Validate() names the field
// that breaks a rule. The HTTP side (body size, tokens, dashboard files) is api/ApiOptions.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "core/common/problems.h"
#include "core/identification/identification.h"
#include "service/wire_input.h"

namespace heatmpc::service {

struct ServiceOptions {
  // Samples in one measurements body; more is kResourceExhausted (bounds the work one
  // request does).
  size_t max_samples_per_request = 1000;
  // Points in one forecast; more is kResourceExhausted. 2000 is 20 days of 15-minute points.
  size_t max_forecast_points = 2000;
  // A sample or step time later than wall clock + this is refused ("in the future"), s: a
  // clock a few minutes fast is tolerated, a wrong date is not (it would freeze the house:
  // later samples at the right time could no longer step). Simulations may run in the
  // past (2021) but never ahead of the real clock.
  int64_t max_future_s = 600;
  // No time before this is plausible operation (2000-01-01T00:00:00Z), s since the epoch.
  int64_t earliest_time_s = 946684800;
  // Retention (docs/service.md), each counted back from the house's newest time. Raw
  // sample bodies, setpoint rows and per-step events are kept this long, and a loop
  // snapshot and plan a day; older days keep their history as quarter-hour means (for
  // years). Also: a house without history refuses data older than the wall clock minus
  // this unless accept_past_data, s.
  int64_t retention_s = 30 * 86400;
  // History points are kept as stored this long (at most retention_s), then folded into
  // quarter-hour means: the same 15-minute series, a sixth of the bytes, s.
  int64_t full_points_s = 2 * 86400;
  // Every loop snapshot and plan is kept this long (at most retention_s; a rewind within
  // it resumes from the exact slot), then the first of each day until retention_s, s.
  int64_t full_snapshots_s = 86400;
  // How often the background thinning looks for days past retention_s (Service::
  // StartRetention), s; it thins one day per transaction and pauses between them.
  int64_t retention_interval_s = 3600;
  // Replays and simulations drive houses through past times (the demo starts in 2021):
  // accept data older than retention_s on houses without history. Off for real houses.
  bool accept_past_data = false;
  // Forecast points may reach this far beyond wall clock + max_future_s, s.
  int64_t max_forecast_ahead_s = 14 * 86400;
  // Data older than the house's last control step minus this is refused ("before the
  // stored horizon"): late data is welcome, archaeology is not, s.
  int64_t max_backfill_s = 7 * 86400;
  // KPIs: the comfort band is reference +- this; discomfort integrates deviations outside, K.
  double comfort_band_k = 1.0;
  // Threads that run control steps (solver work); the request threads only wait on them.
  int step_workers = 2;
  // Overload: a write that would run a control step while this many steps already wait
  // for a worker is refused before anything is stored (kUnavailable, reason "overloaded";
  // HTTP 503 with Retry-After), so waiting solves cannot take every request thread and
  // queue without bound. Keep it below the HTTP threads minus step_workers: the threads
  // left over keep serving reads, which never wait for a solve. 0: a step is admitted
  // only when a worker is free for it.
  int max_queued_steps = 16;
  // What a refused client is told to wait before sending again (Retry-After), s.
  int overload_retry_after_s = 5;
  InputRanges ranges;
  std::string version = "0";
  // Wall clock, seconds since the epoch; injectable for tests.
  std::function<int64_t()> now_s;
  // Where the service reports what an operator must see (a control step that threw);
  // the server logs it. May be empty.
  std::function<void(const std::string& message)> log_error;
  // What an operator may want to read (the nightly fits). May be empty.
  std::function<void(const std::string& message)> log_info;

  // Model versions, fits and shadow mode (docs/identification.md).
  // The mode of a house created on this server: "shadow" (setpoints advisory until a fit
  // passes validation and the house is switched to active) or "active". Houses stored
  // before model versions existed are active.
  std::string new_house_mode = "shadow";
  // An accepted fit becomes the active model version, and a house in shadow mode switches
  // to active; off: the user chooses (PUT .../model/active, PUT .../mode).
  bool adopt_accepted_fits = false;
  // The nightly fit: minutes after 00:00 UTC of the wall clock (-1: off), and its window,
  // days, ending at the house's newest sample.
  int identify_at_minute = -1;
  int identify_days = 14;
  // Held out for validation, days (the fit window is the rest).
  double identify_holdout_days = 3.0;
  // A fit's time budget: Levenberg-Marquardt iterations per stage (a fit of 14 days of the
  // 11-room house takes 2-5 s at 40; docs/identification.md).
  int identify_max_iterations = 40;
  // ...and wall-clock seconds per fit (0: none): a fit that reaches it stops, is validated
  // and stored as rejected with the reason (docs/identification.md, "Time budget and
  // cancellation"). The default leaves a 14-day fit with the daily gains on a loaded box
  // (about 160 s measured) far inside it and stops a runaway before the next night.
  double identify_time_budget_s = 900.0;
  // The identification itself; null: core's Identify. Injectable for tests.
  std::function<StatusOr<IdentificationResult>(const HouseConfig&, const IdentificationData&,
                                               const IdentificationOptions&)>
      identify;

  // Every problem, each naming its field (the option's name) and the rule; empty: valid.
  FieldProblems Validate() const;
};

}  // namespace heatmpc::service
