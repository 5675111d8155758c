#pragma once
// One house as the service runs it: its configuration, its control engine, the control
// loop state, references, the forecasts the next step will use, and a published
// read-only snapshot of the latest outputs. Knows no HTTP: every call returns a Status
// (reasons: "time_in_future", "before_horizon" (kInvalidArgument), "slot_already_stepped"
// (kFailedPrecondition), "storage_error", "control_step_failed" (kInternal)), and field()
// names the input to blame.
//
// Concurrency: every write (measurements, references, forecasts, control steps) holds the
// house's write mutex, so writes to one house are serialised and never interleave with
// its control step; a control step runs on the shared WorkerPool while the mutex is held.
// Reads never take the write mutex: they copy the shared_ptr of the latest snapshot
// (swapped under a mutex held for a pointer copy), so a read never waits for a solve.
// Writes to different houses only meet in the store's commit (one SQLite writer).
//
// Durability: a write is committed to the store before memory changes and before the
// call returns; a control step's outcome (setpoints, loop state, plan, events) is committed
// in one transaction, and memory moves on only after it did.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/signals/reference_schedule.h"
#include "db/store.h"
#include "service/control_engine.h"
#include "service/forecast_buffer.h"
#include "service/latest_values.h"
#include "service/metrics.h"
#include "service/service_options.h"
#include "service/thread_annotations.h"
#include "service/wire_input.h"
#include "service/worker_pool.h"

namespace heatmpc::service {

// What reads see; immutable once published.
struct HouseSnapshot {
  Setpoints setpoints;
  int64_t setpoints_computed_at_s = 0;  // wall clock; 0 = initial
  std::vector<std::string> notes;       // of the last step
  std::vector<RoomStatus> rooms;        // of the last step: each room cold, ok or warm, why
  FollowingState following;             // of the last step: did the house follow its commands
  // Outside replays (ServiceOptions::accept_past_data false): setpoints whose valid_until is
  // more than stale_after_s behind the server clock are stale, whenever their data arrived.
  bool stale_by_data_time = false;
  // Grid limits pushed over REST (PUT .../grid-limits); the house file's windows are added
  // where they are used (MergeGridLimits).
  std::vector<GridLimitInterval> grid_limits_pushed;
  std::optional<BudgetPlan> plan;
  int64_t plan_computed_wall_s = 0;  // wall clock the plan was computed; 0 = unknown
  std::vector<RoomEstimate> estimates;
  int64_t estimate_time_s = 0;
  std::vector<double> references_c;  // house order: in force at the house's clock
  ReferenceSchedule schedule;        // weekly switch points and away override, as set
  int64_t last_step_s = 0;           // house clock; 0 = never
  int64_t last_step_wall_s = 0;      // wall clock of the last step; 0 = never
  int64_t last_measurement_s = 0;    // newest sample stored (house clock)
  // Wall clock when the newest room temperature arrived; 0 = never (read-time staleness).
  int64_t last_room_received_wall_s = 0;
  // For the frost-safe setpoint a read gives once data have stopped (ServedSetpoints).
  int64_t last_room_measurement_s = 0;          // house clock of the newest room temperature
  std::optional<double> outdoor_temperature_k;  // newest known
  bool heat_pump_on = false;                    // as last commanded
  std::optional<int64_t> heat_pump_switched_s;
  int64_t steps_run = 0;  // since the server started
  // Shadow mode: the setpoints are advice, the house's own thermostats act.
  bool advisory = false;
  // The requested excitation day's start (docs/identification.md), as stored.
  std::optional<int64_t> excitation_start_s;
  // Why the house's last sample or step could not be stored (the database is full or
  // failing); empty once a write succeeds again. Setpoints are then the last stored ones.
  std::string storage_error;
};

// What a measurements post did beyond storing: steps run, and what the client should know.
struct MeasurementsOutcome {
  int steps_run = 0;
  // e.g. "the sample at 2021-01-04T05:00:00Z is older than the house's last control step
  // (2021-01-05T00:00:00Z): stored for history, it cannot step"
  std::vector<std::string> warnings;
};

// A stored forecast as read back (GET .../forecasts/<kind>).
struct ForecastReading {
  int64_t issued_at_s = 0;  // 0 = never issued
  std::vector<db::ForecastPointRecord> points;
};

class HouseRuntime {
 public:
  static StatusOr<std::unique_ptr<HouseRuntime>> Open(const HouseConfig& house,
                                                      std::unique_ptr<ControlEngine> engine,
                                                      db::Store* store,
                                                      const ServiceOptions* options,
                                                      Metrics* metrics, WorkerPool* pool);

  const HouseConfig& house() const { return house_; }
  // The tariffs in force (docs/prices.md): those PUT .../forecast-sources set, else the
  // house file's. Used for uploaded spot prices, the plan's export prices and the KPIs.
  TariffConfig tariffs() const;
  // Set by the forecast-sources resource (nullopt: back to the house file's).
  void SetTariffs(std::optional<TariffConfig> tariffs);
  // house() with the tariffs in force.
  HouseConfig HouseWithTariffs() const;
  std::shared_ptr<const HouseSnapshot> snapshot() const;

  // Stores the samples, then runs the control step of each new slot a sample opens.
  // pointers[i] names sample i in the caller's input. A sample at a time already stored is
  // merged into it field by field (home automation posts one sensor per change); a step
  // uses the newest value of each field at most operation.measurement_max_age_s old.
  // Refused samples store nothing.
  Status AddMeasurements(std::vector<Measurement> samples, const std::vector<std::string>& pointers,
                         MeasurementsOutcome* outcome);
  // Deletes the stored samples in [from_s, to_s) (a sensor that sent rubbish), recorded as
  // an event "samples_deleted"; *deleted counts them. Issued setpoints stay.
  Status DeleteMeasurements(int64_t from_s, int64_t to_s, int64_t* deleted);
  // Rewinds the house's clock to before to_s: everything received or decided at or after
  // to_s is deleted and the control loop resumes from its newest state before it (a
  // sample with a wrong future date froze the house). Recorded as an event "clock_rewound".
  Status Rewind(int64_t to_s);
  // Manual references: each holds from the house's clock until the room's next scheduled
  // switch point (for a room without a schedule: until the next change).
  Status SetReferences(const std::vector<std::pair<int, double>>& references);
  // Replaces the weekly schedule (schedule.rooms; its away is ignored), stored and recorded
  // as an event "schedule_set" with the body. docs/schedules.md.
  Status SetSchedule(const ReferenceSchedule& schedule);
  // Sets (or with nullopt clears) the away override: events "away_set", "away_cleared".
  // An override that ends at or before the house's clock is refused (InvalidArgument,
  // field /until).
  Status SetAway(const std::optional<AwayOverride>& away);
  // Replaces the grid limits pushed by the grid operator's signal (ParseGridLimits checked
  // them), stored and recorded as an event "grid_limits_set" with the body; an empty list
  // clears them. The house file's grid_limits windows always hold besides.
  Status SetGridLimits(const std::vector<GridLimitInterval>& intervals);
  // The excitation day (thesis Table 2.1, docs/identification.md): requests the day from
  // the slot of start_s, event "excitation_requested" (a request replaces an earlier one).
  // InvalidArgument naming /start when the start lies more than a slot before the house's
  // clock ("start_in_past") or more than kExcitationMaxAheadS after it ("start_too_far").
  Status RequestExcitation(int64_t start_s);
  // Cancels the request: a day under way ends at once (event "excitation_ended"), one not
  // begun is dropped ("excitation_cancelled"), a finished one cleared ("excitation_cleared").
  // NotFound "no_excitation_day" without one.
  Status CancelExcitation();
  static constexpr int64_t kExcitationMaxAheadS = 14 * 86400;
  Status PutForecast(ForecastKind kind, const ParsedForecast& forecast);
  // The step of the slot containing time_s, with the newest sample at or before it.
  Status RunStep(int64_t time_s);
  StatusOr<ForecastReading> ReadForecast(ForecastKind kind, int64_t from_s, int64_t to_s) const;
  // The stored samples with from_s <= time < to_s, decoded, in time order (identification
  // reads them; takes no write mutex, so it never waits for a control step).
  StatusOr<std::vector<Measurement>> StoredSamples(int64_t from_s, int64_t to_s) const;
  // Shadow mode (docs/identification.md): the setpoints are advisory, the house keeps its
  // own thermostats. Set by the service from the stored mode.
  bool advisory() const { return advisory_.load(); }
  void SetAdvisory(bool advisory);
  // The model version the house runs with (0: none recorded).
  int model_version() const { return model_version_.load(); }
  void SetModelVersion(int version) { model_version_.store(version); }
  // The house is being replaced or deleted: waits for a write in progress, then refuses
  // every later write (FailedPrecondition "house_replaced": send it again).
  void Retire();
  void Unretire();  // the replacement failed: carry on

 private:
  HouseRuntime(const HouseConfig& house, std::unique_ptr<ControlEngine> engine, db::Store* store,
               const ServiceOptions* options, Metrics* metrics, WorkerPool* pool);
  Status Restore();
  // The stored sample body as a Measurement.
  StatusOr<Measurement> DecodeStored(const std::string& body) const;
  // The *Locked functions run with write_mutex_ held (REQUIRES: clang checks every call).
  // Overload: Unavailable "overloaded" when every worker is busy and
  // options.max_queued_steps steps already wait; checked before anything of a write that
  // would step is stored.
  Status AdmitStepLocked() const REQUIRES(write_mutex_);
  // The step of the slot containing time_s, with the newest fields known then.
  Status StepLocked(int64_t time_s) REQUIRES(write_mutex_);
  // The engine's step, behind the barrier: an exception becomes the fail-safe step.
  StatusOr<ControlStepResult> RunEngineLocked(const ControlStepInputs& inputs, int64_t slot_s,
                                              ControlLoopState* next, double* step_s)
      REQUIRES(write_mutex_);
  // A sample or step time: not in the future (max_future_s) and not too old.
  Status CheckTimeLocked(int64_t time_s, const std::string& field) const REQUIRES(write_mutex_);
  // Not before plausible operation, not older than retention on a house without history,
  // not more than max_backfill_s before its last step.
  Status CheckNotTooOldLocked(int64_t time_s, const std::string& field) const
      REQUIRES(write_mutex_);
  // *left_out names the fields too old (or never sent) to count.
  ControlStepInputs InputsLocked(int64_t time_s, std::vector<std::string>* left_out) const
      REQUIRES(write_mutex_);
  void PublishLocked() REQUIRES(write_mutex_);
  // The house's clock: its newest sample, else its last step, else (never stepped) now.
  int64_t HouseTimeLocked() const REQUIRES(write_mutex_);
  Status RestoreReferencesLocked() REQUIRES(write_mutex_);

  const HouseConfig house_;
  const std::unique_ptr<ControlEngine> engine_;
  db::Store* const store_;
  const ServiceOptions* const options_;
  Metrics* const metrics_;
  WorkerPool* const pool_;

  std::atomic<bool> advisory_{false};
  std::atomic<int> model_version_{0};

  Mutex write_mutex_;
  bool retired_ GUARDED_BY(write_mutex_) = false;
  Status RetiredError() const REQUIRES(write_mutex_);
  ControlLoopState state_ GUARDED_BY(write_mutex_);
  bool fresh_ GUARDED_BY(write_mutex_) =
      true;  // no step yet: state_ is re-initialised at the first step's slot
  std::vector<ManualReference> manual_
      GUARDED_BY(write_mutex_);  // house order, K, with the house time set
  ReferenceSchedule schedule_ GUARDED_BY(write_mutex_);
  std::vector<GridLimitInterval> grid_limits_pushed_ GUARDED_BY(write_mutex_);
  mutable Mutex tariffs_mutex_;
  std::optional<TariffConfig> tariffs_override_ GUARDED_BY(tariffs_mutex_);
  std::optional<int64_t> excitation_start_s_
      GUARDED_BY(write_mutex_);  // the stored request, if any
  ForecastBuffer forecasts_ GUARDED_BY(write_mutex_);
  LatestValues latest_ GUARDED_BY(write_mutex_);
  int64_t last_room_received_wall_s_ GUARDED_BY(write_mutex_) = 0;
  int64_t setpoints_computed_at_s_ GUARDED_BY(write_mutex_) = 0;
  int64_t plan_computed_wall_s_ GUARDED_BY(write_mutex_) = 0;  // wall clock; 0 = unknown
  int64_t last_step_wall_s_ GUARDED_BY(write_mutex_) = 0;
  int64_t steps_run_ GUARDED_BY(write_mutex_) = 0;
  std::string storage_error_ GUARDED_BY(write_mutex_);  // see HouseSnapshot::storage_error
  // Samples of the request being handled that StepLocked stores with its step; null when
  // none are waiting (AddMeasurements).
  db::SampleBatch* pending_samples_ GUARDED_BY(write_mutex_) = nullptr;
  std::vector<std::string> notes_ GUARDED_BY(write_mutex_);
  std::vector<RoomStatus> rooms_ GUARDED_BY(write_mutex_);
  std::vector<RoomEstimate> estimates_ GUARDED_BY(write_mutex_);

  mutable Mutex snapshot_mutex_;
  std::shared_ptr<const HouseSnapshot> snapshot_ GUARDED_BY(snapshot_mutex_);
};

// The setpoints a read serves now (GET .../setpoints, MQTT): the last step's, or, once no
// room measurement has arrived for operation.stale_after_s of wall-clock time (or no step
// has run for that long plus a slot), the frost-safe setpoint for the slot the house's
// clock has reached, marked stale with the reason. Staleness is judged at read time, so a
// house whose sensor feed died is told so even though no step runs. Outside replays the
// data's own time counts too: setpoints valid until more than stale_after_s before the
// server clock are stale even when the sample that made them arrived just now (a sample
// posted now with a time 2 h ago).
Setpoints ServedSetpoints(const HouseSnapshot& snapshot, const HouseConfig& house,
                          int64_t now_wall_s);
// When (wall clock) the last step's setpoints go stale at read time.
int64_t StaleAtReadFromWallS(const HouseSnapshot& snapshot, const HouseConfig& house);

// Area-weighted means of the estimates (eq. 4.10), K.
double MeanRoomTemperatureK(const HouseConfig& house, const std::vector<RoomEstimate>& estimates);
double MeanFloorTemperatureK(const HouseConfig& house, const std::vector<RoomEstimate>& estimates);

}  // namespace heatmpc::service
