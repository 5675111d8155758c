#pragma once
// One house as the service runs it: its configuration, its control engine, the control
// loop state, references, the forecasts the next step will use, and a published
// read-only snapshot of the latest outputs.
//
// Concurrency: every write (measurements, references, forecasts, control steps) holds the
// house's write mutex, so writes to one house are serialised and never interleave with
// its control step; a control step runs on the shared WorkerPool while the mutex is held.
// Reads never take the write mutex: they copy the shared_ptr of the latest snapshot
// (swapped under a mutex held for a pointer copy), so a read never waits for a solve.
// Writes to different houses only meet in the store's commit (one SQLite writer).
//
// Durability: a write is committed to the store before memory changes and before the
// response; a control step's outcome (setpoints, loop state, plan, events) is committed in
// one transaction, and memory moves on only after it did.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "api/control_engine.h"
#include "api/http_types.h"
#include "api/metrics.h"
#include "api/service_options.h"
#include "api/validation.h"
#include "api/worker_pool.h"
#include "db/store.h"

namespace heatmpc::api {

// What reads see; immutable once published.
struct HouseSnapshot {
  Setpoints setpoints;
  int64_t setpoints_computed_at_s = 0;  // wall clock; 0 = initial
  std::vector<std::string> notes;       // of the last step
  std::optional<BudgetPlan> plan;
  std::vector<RoomEstimate> estimates;
  int64_t estimate_time_s = 0;
  std::vector<double> references_c;  // house order
  int64_t last_step_s = 0;           // house clock; 0 = never
  int64_t last_step_wall_s = 0;      // wall clock of the last step; 0 = never
  int64_t last_measurement_s = 0;    // newest sample stored (house clock)
  int64_t steps_run = 0;             // since the server started
};

class HouseRuntime {
 public:
  static StatusOr<std::unique_ptr<HouseRuntime>> Open(const HouseConfig& house,
                                                      std::unique_ptr<ControlEngine> engine,
                                                      db::Store* store,
                                                      const ServiceOptions* options,
                                                      Metrics* metrics, WorkerPool* pool);

  const HouseConfig& house() const { return house_; }
  std::shared_ptr<const HouseSnapshot> snapshot() const;

  // Stores the samples, then runs the control step of each new slot a sample opens.
  // *steps_run counts them. False with *error when refused (nothing stored then).
  bool AddMeasurements(std::vector<Measurement> samples, const std::vector<std::string>& pointers,
                       int* steps_run, ApiError* error);
  bool SetReferences(const std::vector<std::pair<int, double>>& references, ApiError* error);
  bool PutForecast(ForecastKind kind, const ParsedForecast& forecast, ApiError* error);
  // POST .../control/step: the step of the slot containing time_s, with the newest sample.
  bool RunStep(int64_t time_s, ApiError* error);

  // History series this house can have (GET .../history/series).
  std::vector<std::string> SeriesNames() const;
  // The series stored from measurements (replaced when a sample is posted again).
  std::vector<std::string> MeasurementSeries() const;

 private:
  HouseRuntime(const HouseConfig& house, std::unique_ptr<ControlEngine> engine, db::Store* store,
               const ServiceOptions* options, Metrics* metrics, WorkerPool* pool);
  Status Restore();
  // Requires write_mutex_.
  bool StepLocked(int64_t time_s, const Measurement& measurement, ApiError* error);
  bool CheckTimeLocked(int64_t time_s, const std::string& field, ApiError* error) const;
  ControlStepInputs InputsLocked(int64_t time_s, const Measurement& measurement) const;
  void TrimForecastsLocked(int64_t before_s);
  void PublishLocked();
  std::vector<db::SeriesValue> MeasurementValues(const Measurement& m) const;

  const HouseConfig house_;
  const std::unique_ptr<ControlEngine> engine_;
  db::Store* const store_;
  const ServiceOptions* const options_;
  Metrics* const metrics_;
  WorkerPool* const pool_;

  std::mutex write_mutex_;
  // Everything below is GUARDED_BY(write_mutex_).
  ControlLoopState state_;
  bool fresh_ = true;  // no step yet: state_ is re-initialised at the first step's slot
  std::vector<double> references_c_;
  Forecasts forecasts_;
  Measurement latest_measurement_;
  bool has_measurement_ = false;
  int64_t setpoints_computed_at_s_ = 0;
  int64_t last_step_wall_s_ = 0;
  int64_t steps_run_ = 0;
  std::vector<std::string> notes_;
  std::vector<RoomEstimate> estimates_;

  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const HouseSnapshot> snapshot_;  // GUARDED_BY(snapshot_mutex_)
};

// Area-weighted means of the estimates (eq. 4.10), K.
double MeanRoomTemperatureK(const HouseConfig& house, const std::vector<RoomEstimate>& estimates);
double MeanFloorTemperatureK(const HouseConfig& house, const std::vector<RoomEstimate>& estimates);

}  // namespace heatmpc::api
