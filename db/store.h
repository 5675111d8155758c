#pragma once
// Everything the service stores about its houses (docs/service.md, "Storage schema"):
// house files, measurements, forecasts, reference changes, setpoints, plans, control-loop
// snapshots, events, and the narrow (house, series, time) history table.
//
// Every write method is one transaction: it commits fully (durable on return with
// synchronous=FULL) or changes nothing. Opaque text columns (measurement bodies, plans,
// loop states) are stored as the caller encodes them; db/ never parses them.
//
// Thread-safety: safe to call from any thread. Writes share one connection behind a
// mutex (SQLite has one writer at a time anyway); reads take a connection from a pool, so
// in WAL mode they never wait for a writer.

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "core/signals/signals.h"
#include "db/database.h"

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

// One measurement sample: its raw (normalised) body and the history values it yields.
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

class Store {
 public:
  static StatusOr<std::unique_ptr<Store>> Open(const std::string& path,
                                               const StoreOptions& options = {});
  ~Store();

  // FailedPrecondition when the id exists.
  Status CreateHouse(const StoredHouse& house);
  StatusOr<std::vector<StoredHouse>> Houses();

  // Stores samples; a sample at a stored time replaces it (its old history values under
  // replaced_series are deleted first).
  Status AddMeasurements(const std::string& house_id, const std::vector<MeasurementRecord>& samples,
                         const std::vector<std::string>& replaced_series, int64_t received_at_s);
  // Stores a step; with samples, also stores them as AddMeasurements would, in the same
  // transaction (the samples that opened the slot and its step: one commit, one fsync).
  Status SaveStep(const std::string& house_id, const StepRecord& step,
                  const SampleBatch* samples = nullptr);
  StatusOr<std::optional<LoopStateRecord>> LatestLoopState(const std::string& house_id);
  // Wall clock at which the step of slot time_s ran, if it is stored.
  StatusOr<std::optional<int64_t>> StepComputedAt(const std::string& house_id, int64_t time_s);
  StatusOr<std::optional<MeasurementRecord>> LatestMeasurement(const std::string& house_id);

  // Deletes the kind's points from points.front().time_s on and inserts points.
  Status ReplaceForecast(const std::string& house_id, const std::string& kind, int64_t issued_at_s,
                         int64_t received_at_s, const std::vector<ForecastPointRecord>& points);
  StatusOr<std::vector<ForecastPointRecord>> Forecast(const std::string& house_id,
                                                      const std::string& kind, int64_t from_s,
                                                      int64_t to_s);
  // Time of the newest forecast issue of a kind (0 = none).
  StatusOr<int64_t> ForecastIssuedAt(const std::string& house_id, const std::string& kind);

  // Appends reference changes. (The history series reference_c.<room> holds the reference
  // each control step used, written by SaveStep.)
  Status SaveReferences(const std::string& house_id, const std::vector<ReferenceRecord>& changes,
                        int64_t house_time_s, int64_t changed_at_s);
  // The newest reference per room that has one.
  StatusOr<std::map<std::string, double>> References(const std::string& house_id);
  // The same with the house time of each (a manual reference holds until the room's next
  // scheduled switch point after it).
  StatusOr<std::map<std::string, StoredReference>> ReferencesWithTimes(const std::string& house_id);
  // Replaces (body) or deletes (nullopt) the house's reference setting of kind "schedule"
  // or "away" and records event, in one transaction.
  Status SaveReferenceSetting(const std::string& house_id, const std::string& kind,
                              const std::optional<std::string>& body, int64_t house_time_s,
                              int64_t updated_at_s, const EventRecord& event);
  // The body the last SaveReferenceSetting stored; nullopt when none (or deleted).
  StatusOr<std::optional<std::string>> ReferenceSetting(const std::string& house_id,
                                                        const std::string& kind);

  // Points of one series with from_s <= time_s < to_s, in time order: the stored points,
  // and for thinned days (ThinDay) one point per quarter hour at its start, the mean of the
  // points it held (count says how many).
  StatusOr<std::vector<SeriesPoint>> Series(const std::string& house_id, const std::string& series,
                                            int64_t from_s, int64_t to_s);
  // Stored samples with from_s <= time_s < to_s, in time order (series values not filled).
  StatusOr<std::vector<MeasurementRecord>> Measurements(const std::string& house_id, int64_t from_s,
                                                        int64_t to_s);
  // Deletes the samples in [from_s, to_s) and their series (replaced_series), and records
  // the event; *deleted counts the samples. One transaction.
  Status DeleteMeasurements(const std::string& house_id, int64_t from_s, int64_t to_s,
                            const std::vector<std::string>& replaced_series,
                            const EventRecord& event, int64_t* deleted);
  // Rewinds the house's clock: deletes everything it received or decided at or after
  // from_s (samples, history points, setpoints, plans, loop states, events), keeps its
  // references and forecasts, and records the event. One transaction.
  Status Rewind(const std::string& house_id, int64_t from_s, const EventRecord& event);
  // Replaces the stored house file (the history stays) and records the event.
  Status ReplaceHouse(const std::string& house_id, const std::string& house_json,
                      const EventRecord& event);
  // Deletes the house and everything stored for it. NotFound when it does not exist.
  Status DeleteHouse(const std::string& house_id);
  // Events of one kind in [from_s, to_s), oldest first.
  StatusOr<std::vector<EventRecord>> Events(const std::string& house_id, const std::string& kind,
                                            int64_t from_s, int64_t to_s);
  // The first and last time of any history point of the house; nullopt when it has none.
  StatusOr<std::optional<std::pair<int64_t, int64_t>>> SeriesTimeSpan(const std::string& house_id);
  StatusOr<int64_t> CountEvents(const std::string& house_id, const std::string& kind,
                                int64_t from_s, int64_t to_s);

  // Retention (docs/service.md), one transaction doing at most one day of each kind:
  // the oldest day before limits.points_before_s that holds points of any of series
  // becomes quarter-hour means (merged into the day's row if it was thinned before); the
  // oldest day before limits.rows_before_s loses its samples, setpoint rows, per-step
  // events (note, fallback, stale), loop states and plans; the oldest day before
  // limits.snapshots_before_s with more than one loop state or plan keeps only its first.
  // Other events, references, forecasts and settings stay. report->day_s is 0 when nothing
  // was left to do.
  Status ThinDay(const std::string& house_id, const std::vector<std::string>& series,
                 const ThinLimits& limits, ThinReport* report);
  // Sets the page limit (see StoreOptions); 0 restores SQLite's default maximum.
  Status SetMaxPageCount(int64_t pages);

  // A house's forecast-source settings (JSON of the house file's "forecast_sources"
  // section) as the API set them, replacing earlier ones; nullopt when never set.
  Status SaveForecastSourceSettings(const std::string& house_id, const std::string& settings_json,
                                    int64_t updated_at_s);
  StatusOr<std::optional<std::string>> ForecastSourceSettings(const std::string& house_id);

  // Model versions (docs/identification.md). Appends a version (numbered after the newest)
  // and records the event; with activate, the version also becomes the house's file and its
  // active version. One transaction. *version gets the number.
  Status AddModelVersion(const std::string& house_id, ModelVersionRecord* version, bool activate,
                         const EventRecord& event);
  // Makes a stored version the house's file and active version, records the event.
  // NotFound for an unknown version.
  Status ActivateModelVersion(const std::string& house_id, int version, const EventRecord& event);
  // All versions, oldest first; report_json left empty unless with_reports.
  StatusOr<std::vector<ModelVersionRecord>> ModelVersions(const std::string& house_id,
                                                          bool with_reports);
  StatusOr<std::optional<ModelVersionRecord>> ModelVersion(const std::string& house_id,
                                                           int version);
  // The house's active version and mode ({0, "active"} when never recorded).
  StatusOr<HouseModelRecord> HouseModel(const std::string& house_id);
  // Sets the mode ("shadow" or "active") and records the event.
  Status SetHouseMode(const std::string& house_id, const std::string& mode, int64_t updated_at_s,
                      const EventRecord& event);
  // Fit jobs. AddFitJob assigns job->id.
  Status AddFitJob(FitJobRecord* job);
  Status UpdateFitJob(const FitJobRecord& job);
  StatusOr<std::optional<FitJobRecord>> FitJob(const std::string& house_id, int64_t id);
  // Newest first, at most limit.
  StatusOr<std::vector<FitJobRecord>> FitJobs(const std::string& house_id, int limit);
  // At start: every job left queued or running by a stop or crash is marked failed with
  // the reason (nothing it would have changed was changed). *marked counts them.
  Status FailUnfinishedFitJobs(int64_t now_s, const std::string& reason, int* marked);

 private:
  class ReadLease;
  Store() = default;
  sqlite3* AcquireReader();
  void ReleaseReader(sqlite3* db);

  std::mutex write_mutex_;
  std::unique_ptr<Database> writer_;  // GUARDED_BY(write_mutex_)
  std::mutex read_mutex_;
  std::condition_variable reader_free_;
  std::vector<std::unique_ptr<Database>> readers_;
  std::vector<sqlite3*> free_readers_;  // GUARDED_BY(read_mutex_)
};

}  // namespace heatmpc::db
