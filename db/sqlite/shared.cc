#include "db/sqlite/shared.h"

#include "db/statement.h"

namespace heatmpc::db::sqlite {

int64_t FloorDay(int64_t time_s) {
  const int64_t r = time_s % kDayS;
  return r < 0 ? time_s - r - kDayS : time_s - r;
}

Status InsertValues(sqlite3* db, const std::string& house_id, int64_t time_s,
                    const std::vector<SeriesValue>& values) {
  Statement insert(db,
                   "INSERT OR REPLACE INTO series_points (house_id, series, time_s, value) "
                   "VALUES (?, ?, ?, ?)");
  for (const SeriesValue& v : values) {
    insert.Bind(1, house_id).Bind(2, v.series).Bind(3, time_s).Bind(4, v.value);
    if (Status s = insert.Run(); !s.ok()) return s;
  }
  return insert.status();
}

Status WriteSamples(sqlite3* db, const std::string& house_id,
                    const std::vector<MeasurementRecord>& samples,
                    const std::vector<std::string>& replaced_series, int64_t received_at_s) {
  Statement existing(db, "SELECT 1 FROM measurements WHERE house_id = ? AND time_s = ?");
  Statement remove(db,
                   "DELETE FROM series_points WHERE house_id = ? AND series = ? AND time_s = ?");
  Statement insert(db,
                   "INSERT OR REPLACE INTO measurements (house_id, time_s, received_at_s, body) "
                   "VALUES (?, ?, ?, ?)");
  for (const MeasurementRecord& sample : samples) {
    existing.Bind(1, house_id).Bind(2, sample.time_s);
    const bool replaces = existing.Step();
    existing.Reset();
    if (replaces) {
      for (const std::string& series : replaced_series) {
        remove.Bind(1, house_id).Bind(2, series).Bind(3, sample.time_s);
        if (Status s = remove.Run(); !s.ok()) return s;
      }
    }
    insert.Bind(1, house_id).Bind(2, sample.time_s).Bind(3, received_at_s).Bind(4, sample.body);
    if (Status s = insert.Run(); !s.ok()) return s;
    if (Status s = InsertValues(db, house_id, sample.time_s, sample.values); !s.ok()) return s;
  }
  return existing.status();
}

Status InsertEvent(sqlite3* db, const std::string& house_id, const EventRecord& e) {
  Statement event(db, "INSERT INTO events (house_id, time_s, kind, message) VALUES (?, ?, ?, ?)");
  event.Bind(1, house_id).Bind(2, e.time_s).Bind(3, e.kind).Bind(4, e.message);
  return event.Run();
}

}  // namespace heatmpc::db::sqlite
