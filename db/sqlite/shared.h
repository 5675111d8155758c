#pragma once
// Helpers the SQLite stores share (db/sqlite/*_store.cc): the rows more than one aggregate
// writes inside its own transaction (history values, samples, events) and the day and
// quarter-hour arithmetic of retention.

#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "db/records.h"

namespace heatmpc::db::sqlite {

constexpr int64_t kDayS = 86400;
constexpr int64_t kQuarterS = 900;
constexpr int kQuarters = 96;

// The UTC midnight at or before time_s.
int64_t FloorDay(int64_t time_s);

// One thinned day of one series: per quarter hour the mean and the number of points.
struct QuarterDay {
  float mean[kQuarters];
  uint8_t count[kQuarters] = {};
};

// History values at time_s (inside the caller's transaction).
Status InsertValues(sqlite3* db, const std::string& house_id, int64_t time_s,
                    const std::vector<SeriesValue>& values);
// Samples as AddMeasurements stores them (inside the caller's transaction): a sample at a
// stored time replaces it, its old values under replaced_series deleted first.
Status WriteSamples(sqlite3* db, const std::string& house_id,
                    const std::vector<MeasurementRecord>& samples,
                    const std::vector<std::string>& replaced_series, int64_t received_at_s);
Status InsertEvent(sqlite3* db, const std::string& house_id, const EventRecord& e);

}  // namespace heatmpc::db::sqlite
