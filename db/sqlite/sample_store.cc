// The SQLite SampleStore (db/sample_store.h).
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "db/sqlite/shared.h"
#include "db/sqlite/stores.h"
#include "db/statement.h"

namespace heatmpc::db::sqlite {
namespace {

// Two layouts (docs/service.md, migration 6), told apart by size: plain, 96 float32 means
// (NaN = no point) and, only when some quarter holds more than one point, 96 uint8 counts
// (384 or 480 bytes); or runs, a 1 byte then per run of equal quarters its length, count
// and float32 mean (1 + 6 k bytes, never 384 or 480): most step series (valves, on/off,
// references) hold one value for hours. The shorter one is stored.
void PutFloat(float v, char* out) {
  uint32_t bits = 0;
  std::memcpy(&bits, &v, 4);
  for (int b = 0; b < 4; ++b) out[b] = static_cast<char>((bits >> (8 * b)) & 0xff);
}

float GetFloat(const char* in) {
  uint32_t bits = 0;
  for (int b = 0; b < 4; ++b) {
    bits |= static_cast<uint32_t>(static_cast<unsigned char>(in[b])) << (8 * b);
  }
  float v = 0.0f;
  std::memcpy(&v, &bits, 4);
  return v;
}

std::string EncodeQuarters(const QuarterDay& q) {
  bool counts = false;
  float mean[kQuarters];
  for (int i = 0; i < kQuarters; ++i) {
    counts = counts || q.count[i] > 1;
    mean[i] = q.count[i] > 0 ? q.mean[i] : std::numeric_limits<float>::quiet_NaN();
  }
  std::string runs(1, '\1');
  for (int i = 0; i < kQuarters;) {
    int j = i + 1;
    while (j < kQuarters && q.count[j] == q.count[i] && std::memcmp(&mean[j], &mean[i], 4) == 0) {
      ++j;
    }
    char run[6];
    run[0] = static_cast<char>(j - i);
    run[1] = static_cast<char>(q.count[i]);
    PutFloat(mean[i], run + 2);
    runs.append(run, 6);
    i = j;
  }
  const size_t plain_size = kQuarters * 4 + (counts ? kQuarters : 0);
  if (runs.size() < plain_size) return runs;
  std::string blob(plain_size, '\0');
  for (int i = 0; i < kQuarters; ++i) {
    PutFloat(mean[i], &blob[i * 4]);
    if (counts) blob[kQuarters * 4 + i] = static_cast<char>(q.count[i]);
  }
  return blob;
}

bool DecodeQuarters(const std::string& blob, QuarterDay* q) {
  if (blob.size() == kQuarters * 4 || blob.size() == kQuarters * 5) {
    const bool counts = blob.size() == kQuarters * 5;
    for (int i = 0; i < kQuarters; ++i) {
      q->mean[i] = GetFloat(&blob[i * 4]);
      const bool empty = std::isnan(q->mean[i]);
      q->count[i] = empty ? 0 : counts ? static_cast<uint8_t>(blob[kQuarters * 4 + i]) : 1;
      if (!empty && q->count[i] == 0) q->count[i] = 1;
    }
    return true;
  }
  if (blob.empty() || blob[0] != '\1' || (blob.size() - 1) % 6 != 0) return false;
  int i = 0;
  for (size_t at = 1; at < blob.size(); at += 6) {
    const int length = static_cast<unsigned char>(blob[at]);
    const uint8_t count = static_cast<uint8_t>(blob[at + 1]);
    const float mean = GetFloat(&blob[at + 2]);
    if (length == 0 || i + length > kQuarters) return false;
    for (int k = 0; k < length; ++k, ++i) {
      q->mean[i] = mean;
      q->count[i] = std::isnan(mean) ? 0 : std::max<uint8_t>(count, 1);
    }
  }
  return i == kQuarters;
}

// While alive, the connection's secure_delete is FAST; the setting before is restored.
class SecureDeleteFast {
 public:
  explicit SecureDeleteFast(sqlite3* db) : db_(db) {
    Statement current(db_, "PRAGMA secure_delete");
    if (current.Step()) previous_ = current.Int(0);
    sqlite3_exec(db_, "PRAGMA secure_delete=FAST", nullptr, nullptr, nullptr);
  }
  ~SecureDeleteFast() {
    const std::string restore = "PRAGMA secure_delete=" + std::to_string(previous_);
    sqlite3_exec(db_, restore.c_str(), nullptr, nullptr, nullptr);
  }

 private:
  sqlite3* db_;
  int64_t previous_ = 0;
};

// Raw rows of one day that thinning deletes, by table; the time column of each.
constexpr const char* kThinnedRows[] = {
    "DELETE FROM measurements WHERE house_id = ? AND time_s >= ? AND time_s < ?",
    "DELETE FROM setpoints WHERE house_id = ? AND time_s >= ? AND time_s < ?",
    "DELETE FROM loop_states WHERE house_id = ? AND time_s >= ? AND time_s < ?",
    "DELETE FROM plans WHERE house_id = ? AND computed_at_s >= ? AND computed_at_s < ?",
    ("DELETE FROM events WHERE house_id = ? AND kind IN ('note', 'room_status', 'fallback', "
     "'stale') AND "
     "time_s >= ? AND time_s < ?"),
};

// The oldest time of the sql's MIN over one house (binds house_id, then extra text).
std::optional<int64_t> Oldest(sqlite3* db, const char* sql, const std::string& house_id,
                              const std::string* series, Status* status) {
  Statement min(db, sql);
  min.Bind(1, house_id);
  if (series != nullptr) min.Bind(2, *series);
  std::optional<int64_t> oldest;
  if (min.Step() && !min.IsNull(0)) oldest = min.Int(0);
  if (!min.status().ok()) *status = min.status();
  return oldest;
}

Status FoldPointsDay(sqlite3* db, const std::string& house_id,
                     const std::vector<std::string>& series, int64_t day_s, ThinReport* report) {
  const int64_t end_s = day_s + kDayS;
  Statement select(db,
                   "SELECT time_s, value FROM series_points WHERE house_id = ? AND series = ? "
                   "AND time_s >= ? AND time_s < ?");
  Statement existing(db,
                     "SELECT quarters FROM series_quarters WHERE house_id = ? AND series = ? AND "
                     "day_s = ?");
  Statement upsert(db,
                   "INSERT OR REPLACE INTO series_quarters (house_id, series, day_s, quarters) "
                   "VALUES (?, ?, ?, ?)");
  Statement remove(db,
                   "DELETE FROM series_points WHERE house_id = ? AND series = ? AND time_s >= ? "
                   "AND time_s < ?");
  for (const std::string& name : series) {
    double sum[kQuarters] = {};
    int64_t count[kQuarters] = {};
    select.Bind(1, house_id).Bind(2, name).Bind(3, day_s).Bind(4, end_s);
    int64_t points = 0;
    while (select.Step()) {
      const int i = static_cast<int>((select.Int(0) - day_s) / kQuarterS);
      sum[i] += select.Double(1);
      ++count[i];
      ++points;
    }
    if (!select.status().ok()) return select.status();
    select.Reset();
    if (points == 0) continue;
    // A day thinned before and backfilled since: weigh the old means by their counts.
    existing.Bind(1, house_id).Bind(2, name).Bind(3, day_s);
    QuarterDay q;
    if (existing.Step() && DecodeQuarters(existing.Blob(0), &q)) {
      for (int i = 0; i < kQuarters; ++i) {
        if (q.count[i] == 0) continue;
        sum[i] += static_cast<double>(q.mean[i]) * q.count[i];
        count[i] += q.count[i];
      }
    }
    if (!existing.status().ok()) return existing.status();
    existing.Reset();
    for (int i = 0; i < kQuarters; ++i) {
      q.count[i] = static_cast<uint8_t>(std::min<int64_t>(count[i], 255));
      q.mean[i] = count[i] > 0 ? static_cast<float>(sum[i] / static_cast<double>(count[i])) : 0.0f;
    }
    upsert.Bind(1, house_id).Bind(2, name).Bind(3, day_s).BindBlob(4, EncodeQuarters(q));
    if (Status s = upsert.Run(); !s.ok()) return s;
    remove.Bind(1, house_id).Bind(2, name).Bind(3, day_s).Bind(4, end_s);
    if (Status s = remove.Run(); !s.ok()) return s;
    report->points_thinned += points;
  }
  return Status::Ok();
}

Status RunForDay(sqlite3* db, const char* sql, const std::string& house_id, int64_t day_s,
                 ThinReport* report) {
  Statement rows(db, sql);
  rows.Bind(1, house_id).Bind(2, day_s).Bind(3, day_s + kDayS);
  if (Status s = rows.Run(); !s.ok()) return s;
  report->rows_deleted += sqlite3_changes(db);
  return Status::Ok();
}

}  // namespace

Status SqliteSampleStore::AddMeasurements(const std::string& house_id,
                                          const std::vector<MeasurementRecord>& samples,
                                          const std::vector<std::string>& replaced_series,
                                          int64_t received_at_s) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  if (Status s = WriteSamples(db, house_id, samples, replaced_series, received_at_s); !s.ok()) {
    return s;
  }
  return txn.Commit();
}

StatusOr<std::optional<MeasurementRecord>> SqliteSampleStore::LatestMeasurement(
    const std::string& house_id) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT time_s, body, received_at_s FROM measurements WHERE house_id = ? "
                   "ORDER BY time_s DESC LIMIT 1");
  select.Bind(1, house_id);
  std::optional<MeasurementRecord> record;
  if (select.Step()) record = MeasurementRecord{select.Int(0), select.Text(1), {}, select.Int(2)};
  if (!select.status().ok()) return select.status();
  return record;
}

StatusOr<std::vector<MeasurementRecord>> SqliteSampleStore::Measurements(
    const std::string& house_id, int64_t from_s, int64_t to_s) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT time_s, body, received_at_s FROM measurements WHERE house_id = ? AND "
                   "time_s >= ? AND time_s < ? ORDER BY time_s");
  select.Bind(1, house_id).Bind(2, from_s).Bind(3, to_s);
  std::vector<MeasurementRecord> records;
  while (select.Step()) records.push_back({select.Int(0), select.Text(1), {}, select.Int(2)});
  if (!select.status().ok()) return select.status();
  return records;
}

Status SqliteSampleStore::DeleteMeasurements(const std::string& house_id, int64_t from_s,
                                             int64_t to_s,
                                             const std::vector<std::string>& replaced_series,
                                             const EventRecord& event, int64_t* deleted) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  Statement remove(db,
                   "DELETE FROM measurements WHERE house_id = ? AND time_s >= ? AND time_s < ?");
  remove.Bind(1, house_id).Bind(2, from_s).Bind(3, to_s);
  if (Status s = remove.Run(); !s.ok()) return s;
  *deleted = sqlite3_changes(db);
  Statement series(db,
                   "DELETE FROM series_points WHERE house_id = ? AND series = ? AND time_s >= ? "
                   "AND time_s < ?");
  for (const std::string& name : replaced_series) {
    series.Bind(1, house_id).Bind(2, name).Bind(3, from_s).Bind(4, to_s);
    if (Status s = series.Run(); !s.ok()) return s;
  }
  if (Status s = InsertEvent(db, house_id, event); !s.ok()) return s;
  return txn.Commit();
}

StatusOr<std::vector<SeriesPoint>> SqliteSampleStore::Series(const std::string& house_id,
                                                             const std::string& series,
                                                             int64_t from_s, int64_t to_s) {
  Connections::Reader lease(*connections_);
  std::vector<SeriesPoint> points;
  if (from_s < to_s) {
    // Thinned days first (they are older than any raw point but a late backfill).
    Statement days(lease.get(),
                   "SELECT day_s, quarters FROM series_quarters WHERE house_id = ? AND "
                   "series = ? AND day_s >= ? AND day_s < ? ORDER BY day_s");
    days.Bind(1, house_id).Bind(2, series).Bind(3, FloorDay(from_s)).Bind(4, to_s);
    QuarterDay q;
    while (days.Step()) {
      if (!DecodeQuarters(days.Blob(1), &q)) {
        return Internal("thinned history of '" + series + "' on day " +
                        std::to_string(days.Int(0)) + " does not decode");
      }
      for (int i = 0; i < kQuarters; ++i) {
        const int64_t t = days.Int(0) + i * kQuarterS;
        if (q.count[i] > 0 && t >= from_s && t < to_s) points.push_back({t, q.mean[i], q.count[i]});
      }
    }
    if (!days.status().ok()) return days.status();
  }
  const size_t thinned = points.size();
  Statement select(lease.get(),
                   "SELECT time_s, value FROM series_points WHERE house_id = ? AND series = ? "
                   "AND time_s >= ? AND time_s < ? ORDER BY time_s");
  select.Bind(1, house_id).Bind(2, series).Bind(3, from_s).Bind(4, to_s);
  while (select.Step()) points.push_back({select.Int(0), select.Double(1)});
  if (!select.status().ok()) return select.status();
  if (thinned > 0 && thinned < points.size()) {
    std::inplace_merge(
        points.begin(), points.begin() + static_cast<std::ptrdiff_t>(thinned), points.end(),
        [](const SeriesPoint& a, const SeriesPoint& b) { return a.time_s < b.time_s; });
  }
  return points;
}

StatusOr<std::optional<std::pair<int64_t, int64_t>>> SqliteSampleStore::SeriesTimeSpan(
    const std::string& house_id) {
  Connections::Reader lease(*connections_);
  Statement select(
      lease.get(),
      "SELECT MIN(time_s), MAX(time_s), COUNT(*) FROM series_points WHERE house_id = ?");
  select.Bind(1, house_id);
  std::optional<std::pair<int64_t, int64_t>> span;
  if (select.Step() && select.Int(2) > 0) span = std::make_pair(select.Int(0), select.Int(1));
  if (!select.status().ok()) return select.status();
  // Thinned days hold older history than any raw point.
  Statement days(lease.get(),
                 "SELECT day_s, quarters FROM series_quarters WHERE house_id = ? AND day_s = "
                 "(SELECT MIN(day_s) FROM series_quarters WHERE house_id = ?)");
  days.Bind(1, house_id).Bind(2, house_id);
  QuarterDay q;
  while (days.Step()) {
    if (!DecodeQuarters(days.Blob(1), &q)) continue;
    for (int i = 0; i < kQuarters; ++i) {
      if (q.count[i] == 0) continue;
      const int64_t t = days.Int(0) + i * kQuarterS;
      if (!span) span = std::make_pair(t, t);
      span->first = std::min(span->first, t);
      break;
    }
  }
  if (!days.status().ok()) return days.status();
  return span;
}

Status SqliteSampleStore::ThinDay(const std::string& house_id,
                                  const std::vector<std::string>& series, const ThinLimits& limits,
                                  ThinReport* report) {
  *report = ThinReport();
  constexpr int64_t kNone = std::numeric_limits<int64_t>::max();
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
  Status status;
  // Each MIN is one probe of a (house_id, [series,] time) key.
  int64_t points_day = kNone;
  for (const std::string& name : series) {
    auto t = Oldest(db, "SELECT MIN(time_s) FROM series_points WHERE house_id = ? AND series = ?",
                    house_id, &name, &status);
    if (t) points_day = std::min(points_day, FloorDay(*t));
  }
  if (points_day != kNone && points_day + kDayS > FloorDay(limits.points_before_s)) {
    points_day = kNone;
  }
  int64_t rows_day = kNone;
  for (const char* sql : {"SELECT MIN(time_s) FROM measurements WHERE house_id = ?",
                          "SELECT MIN(time_s) FROM setpoints WHERE house_id = ?",
                          "SELECT MIN(time_s) FROM loop_states WHERE house_id = ?",
                          "SELECT MIN(computed_at_s) FROM plans WHERE house_id = ?"}) {
    auto t = Oldest(db, sql, house_id, nullptr, &status);
    if (t) rows_day = std::min(rows_day, FloorDay(*t));
  }
  if (rows_day != kNone && rows_day + kDayS > FloorDay(limits.rows_before_s)) rows_day = kNone;
  // The oldest day (inside the window) that still has more than one snapshot.
  int64_t snapshots_day = kNone;
  for (const char* sql :
       {"SELECT MIN(d) FROM (SELECT time_s - time_s % 86400 AS d FROM loop_states WHERE "
        "house_id = ?1 AND time_s >= ?2 AND time_s < ?3 GROUP BY d HAVING COUNT(*) > 1)",
        "SELECT MIN(d) FROM (SELECT computed_at_s - computed_at_s % 86400 AS d FROM plans "
        "WHERE house_id = ?1 AND computed_at_s >= ?2 AND computed_at_s < ?3 GROUP BY d HAVING "
        "COUNT(*) > 1)"}) {
    Statement min(db, sql);
    min.Bind(1, house_id)
        .Bind(2, FloorDay(limits.rows_before_s))
        .Bind(3, FloorDay(limits.snapshots_before_s));
    if (min.Step() && !min.IsNull(0)) snapshots_day = std::min(snapshots_day, min.Int(0));
    if (!min.status().ok()) status = min.status();
  }
  if (!status.ok()) return status;
  if (points_day == kNone && rows_day == kNone && snapshots_day == kNone) return Status::Ok();
  // Where SQLite overwrites deleted content with zeros (secure_delete, on in Debian's
  // build), a day's 96 loop snapshots (about 2.8 MB) would be written out again as zeros and
  // fsynced while the writer is held: FAST zeroes only what costs no extra I/O.
  SecureDeleteFast fast(db);
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  if (points_day != kNone) {
    if (Status s = FoldPointsDay(db, house_id, series, points_day, report); !s.ok()) return s;
  }
  if (rows_day != kNone) {
    for (const char* sql : kThinnedRows) {
      if (Status s = RunForDay(db, sql, house_id, rows_day, report); !s.ok()) return s;
    }
  }
  if (snapshots_day != kNone) {
    for (const char* sql :
         {"DELETE FROM loop_states WHERE house_id = ?1 AND time_s >= ?2 AND time_s < ?3 AND "
          "time_s > (SELECT MIN(time_s) FROM loop_states WHERE house_id = ?1 AND time_s >= ?2 "
          "AND time_s < ?3)",
          "DELETE FROM plans WHERE house_id = ?1 AND computed_at_s >= ?2 AND computed_at_s < ?3 "
          "AND computed_at_s > (SELECT MIN(computed_at_s) FROM plans WHERE house_id = ?1 AND "
          "computed_at_s >= ?2 AND computed_at_s < ?3)"}) {
      if (Status s = RunForDay(db, sql, house_id, snapshots_day, report); !s.ok()) return s;
    }
  }
  if (Status s = txn.Commit(); !s.ok()) return s;
  report->day_s = std::min({points_day, rows_day, snapshots_day});
  return Status::Ok();
}

}  // namespace heatmpc::db::sqlite
