#pragma once
// Measurement samples and the (house, series, time) history they and the steps yield, with
// retention: thinning old days to quarter-hour means and deleting old rows.
//
// Every write method is one transaction: it commits fully (durable on return) or changes
// nothing. Thread-safety: an implementation is safe to call from any thread.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "db/records.h"

namespace heatmpc::db {

class SampleStore {
 public:
  virtual ~SampleStore() = default;

  // Stores samples; a sample at a stored time replaces it (its old history values under
  // replaced_series are deleted first).
  virtual Status AddMeasurements(const std::string& house_id,
                                 const std::vector<MeasurementRecord>& samples,
                                 const std::vector<std::string>& replaced_series,
                                 int64_t received_at_s) = 0;
  virtual StatusOr<std::optional<MeasurementRecord>> LatestMeasurement(
      const std::string& house_id) = 0;
  // Stored samples with from_s <= time_s < to_s, in time order (series values not filled).
  virtual StatusOr<std::vector<MeasurementRecord>> Measurements(const std::string& house_id,
                                                                int64_t from_s, int64_t to_s) = 0;
  // Deletes the samples in [from_s, to_s) and their series (replaced_series), and records
  // the event; *deleted counts the samples. One transaction.
  virtual Status DeleteMeasurements(const std::string& house_id, int64_t from_s, int64_t to_s,
                                    const std::vector<std::string>& replaced_series,
                                    const EventRecord& event, int64_t* deleted) = 0;
  // Points of one series with from_s <= time_s < to_s, in time order: the stored points,
  // and for thinned days (ThinDay) one point per quarter hour at its start, the mean of the
  // points it held (count says how many).
  virtual StatusOr<std::vector<SeriesPoint>> Series(const std::string& house_id,
                                                    const std::string& series, int64_t from_s,
                                                    int64_t to_s) = 0;
  // The first and last time of any history point of the house; nullopt when it has none.
  virtual StatusOr<std::optional<std::pair<int64_t, int64_t>>> SeriesTimeSpan(
      const std::string& house_id) = 0;
  // Retention (docs/service.md), one transaction doing at most one day of each kind:
  // the oldest day before limits.points_before_s that holds points of any of series
  // becomes quarter-hour means (merged into the day's row if it was thinned before); the
  // oldest day before limits.rows_before_s loses its samples, setpoint rows, per-step
  // events (note, fallback, stale), loop states and plans; the oldest day before
  // limits.snapshots_before_s with more than one loop state or plan keeps only its first.
  // Other events, references, forecasts and settings stay. report->day_s is 0 when nothing
  // was left to do.
  virtual Status ThinDay(const std::string& house_id, const std::vector<std::string>& series,
                         const ThinLimits& limits, ThinReport* report) = 0;
};

}  // namespace heatmpc::db
