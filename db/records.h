#pragma once
// The values the store takes and gives (docs/service.md, "Storage schema"), shared by every
// backend behind the per-aggregate interfaces (db/house_store.h, db/sample_store.h,
// db/step_store.h, db/forecast_store.h). Opaque text columns (measurement bodies, plans,
// loop states, house files) are stored as the caller encodes them; db/ never parses them.
//
// Thread-safety: plain values.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/signals/signals.h"

namespace heatmpc::db {

struct StoredHouse {
  std::string id;
  std::string house_json;
  int64_t created_at_s = 0;
};

struct SeriesValue {
  std::string series;
  double value = 0.0;
};

struct SeriesPoint {
  int64_t time_s = 0;
  double value = 0.0;
  // Points this one stands for: 1 for a stored point; for a thinned quarter hour (older
  // than the retention window) its value is the mean of count points.
  int64_t count = 1;
};

// One measurement sample: its body (service/stored_sample.h encodes it) and the history
// values it yields.
struct MeasurementRecord {
  int64_t time_s = 0;
  std::string body;
  std::vector<SeriesValue> values;
  int64_t received_at_s = 0;  // wall clock when stored (filled on read)
};

// Samples as AddMeasurements takes them, to be stored with a step (SaveStep).
struct SampleBatch {
  std::vector<MeasurementRecord> samples;
  std::vector<std::string> replaced_series;
  int64_t received_at_s = 0;
};

struct EventRecord {
  int64_t time_s = 0;
  std::string kind;  // "fallback", "stale", "note", "restart", ...
  std::string message;
};

// The outcome of one control step, stored in one transaction.
struct StepRecord {
  int64_t time_s = 0;         // slot start (house clock)
  int64_t computed_at_s = 0;  // wall clock
  Setpoints setpoints;
  std::string loop_state;           // the ControlLoopState after the step, encoded
  std::optional<std::string> plan;  // a new hourly plan, encoded by the caller
  int64_t plan_computed_at_s = 0;
  std::vector<SeriesValue> values;  // history values at time_s
  std::vector<EventRecord> events;
};

struct ForecastPointRecord {
  int64_t time_s = 0;
  double value_a = 0.0;  // weather: outdoor temperature (K); prices: DKK/kWh; pv: W
  double value_b = 0.0;  // weather: solar irradiance (W/m2); else 0
};

struct ReferenceRecord {
  std::string room_id;
  double reference_c = 0.0;
};

// A reference change as stored: the value and the house time it was made at.
struct StoredReference {
  double reference_c = 0.0;
  int64_t house_time_s = 0;
};

struct LoopStateRecord {
  int64_t time_s = 0;
  int64_t saved_at_s = 0;  // wall clock
  std::string state;
};

// One model version of a house (docs/identification.md, "Model versions"): a house file
// the house ran with or a fit, numbered 1, 2, ... per house.
struct ModelVersionRecord {
  int version = 0;           // assigned by AddModelVersion
  int64_t created_at_s = 0;  // wall clock
  std::string origin;        // "house_file", "fit" or "manual"
  std::string description;   // e.g. "fit of 2021-01-04T00:00:00Z .. 2021-01-18T00:00:00Z"
  int64_t window_from_s = 0, window_to_s = 0;  // the data window of a fit (0 otherwise)
  std::string house_json;
  std::string report_json;  // the validation report ("{}" when none); empty when not read
  bool accepted = true;     // a house file is accepted by whoever wrote it
  std::string reason;
  int64_t fit_job = 0;  // the job that made it (0: none)
};

// Which version a house runs with and whether its setpoints are advisory.
struct HouseModelRecord {
  int active_version = 0;       // 0: no version recorded yet
  std::string mode = "active";  // "shadow" or "active"
  int64_t updated_at_s = 0;
};

// A fit job (POST .../model/fits or the nightly run).
struct FitJobRecord {
  int64_t id = 0;  // assigned by AddFitJob
  std::string house_id;
  std::string state;         // queued, running, done, failed, cancelled
  std::string requested_by;  // "api" or "nightly"
  int64_t from_s = 0, to_s = 0;
  int64_t created_at_s = 0, started_at_s = 0, finished_at_s = 0;  // wall clock; 0 = not yet
  int version = 0;                                                // the version it stored (0: none)
  std::string reason;
  // The fit's wall-clock budget asked for, s (0: the server's). Not a stored column: a job
  // does not outlive the process that queued it.
  double time_budget_s = 0.0;
};

struct StoreOptions {
  // Read connections in the pool; more lets more history queries run at once.
  int read_connections = 4;
  // SQLite's page limit for the file (PRAGMA max_page_count); 0 keeps SQLite's default.
  // Testing only: a small limit behaves as a full disk (writes fail with "storage_full").
  int64_t max_page_count = 0;
};

// Where thinning stops, each a house time: days that end at or before the UTC midnight
// at or before a limit are thinned (Store::ThinDay).
struct ThinLimits {
  // History points older than this are folded into quarter-hour means (series_quarters).
  int64_t points_before_s = 0;
  // Samples, setpoint rows, per-step events, loop states and plans older than this are
  // deleted (the retention window).
  int64_t rows_before_s = 0;
  // Loop states and plans older than this (and younger than rows_before_s) keep only the
  // first of each day.
  int64_t snapshots_before_s = 0;
};

// What one ThinDay call did.
struct ThinReport {
  int64_t day_s = 0;           // the oldest day thinned (UTC midnight); 0 when nothing was left
  int64_t points_thinned = 0;  // raw history points folded into quarter-hour means
  int64_t rows_deleted = 0;    // samples, setpoints, loop states, plans, step events
};

}  // namespace heatmpc::db
