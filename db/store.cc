#include "db/store.h"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "db/statement.h"

namespace heatmpc::db {
namespace {

std::string ValvesText(const std::vector<bool>& valves) {
  std::string text;
  for (bool open : valves) text.push_back(open ? '1' : '0');
  return text;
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

constexpr int64_t kDayS = 86400;
constexpr int64_t kQuarterS = 900;
constexpr int kQuarters = 96;

int64_t FloorDay(int64_t time_s) {
  const int64_t r = time_s % kDayS;
  return r < 0 ? time_s - r - kDayS : time_s - r;
}

// One thinned day of one series: per quarter hour the mean and the number of points.
struct QuarterDay {
  float mean[kQuarters];
  uint8_t count[kQuarters] = {};
};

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
    ("DELETE FROM events WHERE house_id = ? AND kind IN ('note', 'fallback', 'stale') AND "
     "time_s >= ? AND time_s < ?"),
};

// Whether the house has a row (inside the caller's transaction).
StatusOr<bool> HouseExists(sqlite3* db, const std::string& house_id) {
  Statement exists(db, "SELECT 1 FROM houses WHERE id = ?");
  exists.Bind(1, house_id);
  if (exists.Step()) return true;
  if (!exists.status().ok()) return exists.status();
  return false;
}

}  // namespace

class Store::ReadLease {
 public:
  explicit ReadLease(Store* store) : store_(store), db_(store->AcquireReader()) {}
  ~ReadLease() { store_->ReleaseReader(db_); }
  sqlite3* get() const { return db_; }

 private:
  Store* store_;
  sqlite3* db_;
};

StatusOr<std::unique_ptr<Store>> Store::Open(const std::string& path, const StoreOptions& options) {
  std::unique_ptr<Store> store(new Store());
  auto writer = Database::Open(path);
  if (!writer.ok()) return writer.status();
  store->writer_ = std::move(writer).value();
  if (options.max_page_count > 0) {
    if (Status st = store->SetMaxPageCount(options.max_page_count); !st.ok()) return st;
  }
  const int readers = path == ":memory:" ? 0 : std::max(1, options.read_connections);
  for (int i = 0; i < readers; ++i) {
    auto reader = Database::Open(path);
    if (!reader.ok()) return reader.status();
    store->free_readers_.push_back((*reader)->handle());
    store->readers_.push_back(std::move(reader).value());
  }
  return store;
}

Store::~Store() = default;

sqlite3* Store::AcquireReader() {
  if (readers_.empty()) {
    // An in-memory database is private to its connection: reads share the writer.
    write_mutex_.lock();
    return writer_->handle();
  }
  std::unique_lock<std::mutex> lock(read_mutex_);
  reader_free_.wait(lock, [this] { return !free_readers_.empty(); });
  sqlite3* db = free_readers_.back();
  free_readers_.pop_back();
  return db;
}

void Store::ReleaseReader(sqlite3* db) {
  if (readers_.empty()) {
    write_mutex_.unlock();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(read_mutex_);
    free_readers_.push_back(db);
  }
  reader_free_.notify_one();
}

Status Store::CreateHouse(const StoredHouse& house) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  StatusOr<bool> exists = HouseExists(db, house.id);
  if (!exists.ok()) return exists.status();
  if (*exists) return FailedPrecondition("house '" + house.id + "' exists");
  Statement insert(db, "INSERT INTO houses (id, house_json, created_at_s) VALUES (?, ?, ?)");
  insert.Bind(1, house.id).Bind(2, house.house_json).Bind(3, house.created_at_s);
  if (Status s = insert.Run(); !s.ok()) return s;
  return txn.Commit();
}

StatusOr<std::vector<StoredHouse>> Store::Houses() {
  ReadLease lease(this);
  Statement select(lease.get(), "SELECT id, house_json, created_at_s FROM houses ORDER BY id");
  std::vector<StoredHouse> houses;
  while (select.Step()) houses.push_back({select.Text(0), select.Text(1), select.Int(2)});
  if (!select.status().ok()) return select.status();
  return houses;
}

namespace {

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

}  // namespace

Status Store::AddMeasurements(const std::string& house_id,
                              const std::vector<MeasurementRecord>& samples,
                              const std::vector<std::string>& replaced_series,
                              int64_t received_at_s) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  if (Status s = WriteSamples(db, house_id, samples, replaced_series, received_at_s); !s.ok()) {
    return s;
  }
  return txn.Commit();
}

Status Store::SaveStep(const std::string& house_id, const StepRecord& step,
                       const SampleBatch* samples) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  if (samples != nullptr) {
    if (Status s = WriteSamples(db, house_id, samples->samples, samples->replaced_series,
                                samples->received_at_s);
        !s.ok()) {
      return s;
    }
  }
  const Setpoints& sp = step.setpoints;
  Statement setpoint(db,
                     "INSERT OR REPLACE INTO setpoints (house_id, time_s, valid_until_s, "
                     "computed_at_s, heat_pump_on, supply_temperature_k, valves_open, source, "
                     "reason, stale, solve_time_ms) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  setpoint.Bind(1, house_id)
      .Bind(2, step.time_s)
      .Bind(3, sp.valid_until_s)
      .Bind(4, step.computed_at_s)
      .Bind(5, int64_t{sp.heat_pump_on})
      .Bind(6, sp.supply_temperature_k)
      .Bind(7, ValvesText(sp.valves_open))
      .Bind(8, std::string(SetpointSourceName(sp.source)))
      .Bind(9, sp.reason)
      .Bind(10, int64_t{sp.stale})
      .Bind(11, sp.solve_time_ms);
  if (Status s = setpoint.Run(); !s.ok()) return s;
  Statement state(db,
                  "INSERT OR REPLACE INTO loop_states (house_id, time_s, saved_at_s, state) "
                  "VALUES (?, ?, ?, ?)");
  state.Bind(1, house_id).Bind(2, step.time_s).Bind(3, step.computed_at_s).Bind(4, step.loop_state);
  if (Status s = state.Run(); !s.ok()) return s;
  if (step.plan) {
    Statement plan(db,
                   "INSERT OR REPLACE INTO plans (house_id, computed_at_s, body) VALUES (?, ?, ?)");
    plan.Bind(1, house_id).Bind(2, step.plan_computed_at_s).Bind(3, *step.plan);
    if (Status s = plan.Run(); !s.ok()) return s;
  }
  Statement event(db, "INSERT INTO events (house_id, time_s, kind, message) VALUES (?, ?, ?, ?)");
  for (const EventRecord& e : step.events) {
    event.Bind(1, house_id).Bind(2, e.time_s).Bind(3, e.kind).Bind(4, e.message);
    if (Status s = event.Run(); !s.ok()) return s;
  }
  if (Status s = InsertValues(db, house_id, step.time_s, step.values); !s.ok()) return s;
  return txn.Commit();
}

StatusOr<std::optional<LoopStateRecord>> Store::LatestLoopState(const std::string& house_id) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT time_s, saved_at_s, state FROM loop_states WHERE house_id = ? "
                   "ORDER BY time_s DESC LIMIT 1");
  select.Bind(1, house_id);
  std::optional<LoopStateRecord> record;
  if (select.Step()) record = LoopStateRecord{select.Int(0), select.Int(1), select.Text(2)};
  if (!select.status().ok()) return select.status();
  return record;
}

StatusOr<std::optional<int64_t>> Store::StepComputedAt(const std::string& house_id,
                                                       int64_t time_s) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT computed_at_s FROM setpoints WHERE house_id = ? AND time_s = ?");
  select.Bind(1, house_id).Bind(2, time_s);
  std::optional<int64_t> computed_at_s;
  if (select.Step()) computed_at_s = select.Int(0);
  if (!select.status().ok()) return select.status();
  return computed_at_s;
}

StatusOr<std::optional<MeasurementRecord>> Store::LatestMeasurement(const std::string& house_id) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT time_s, body, received_at_s FROM measurements WHERE house_id = ? "
                   "ORDER BY time_s DESC LIMIT 1");
  select.Bind(1, house_id);
  std::optional<MeasurementRecord> record;
  if (select.Step()) record = MeasurementRecord{select.Int(0), select.Text(1), {}, select.Int(2)};
  if (!select.status().ok()) return select.status();
  return record;
}

Status Store::ReplaceForecast(const std::string& house_id, const std::string& kind,
                              int64_t issued_at_s, int64_t received_at_s,
                              const std::vector<ForecastPointRecord>& points) {
  if (points.empty()) return InvalidArgument("a forecast needs at least one point");
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  Statement remove(db,
                   "DELETE FROM forecast_points WHERE house_id = ? AND kind = ? AND time_s >= ?");
  remove.Bind(1, house_id).Bind(2, kind).Bind(3, points.front().time_s);
  if (Status s = remove.Run(); !s.ok()) return s;
  Statement insert(db,
                   "INSERT OR REPLACE INTO forecast_points (house_id, kind, time_s, value_a, "
                   "value_b) VALUES (?, ?, ?, ?, ?)");
  for (const ForecastPointRecord& p : points) {
    insert.Bind(1, house_id).Bind(2, kind).Bind(3, p.time_s).Bind(4, p.value_a).Bind(5, p.value_b);
    if (Status s = insert.Run(); !s.ok()) return s;
  }
  Statement issue(db,
                  "INSERT INTO forecast_issues (house_id, kind, issued_at_s, received_at_s, "
                  "first_time_s, point_count) VALUES (?, ?, ?, ?, ?, ?)");
  issue.Bind(1, house_id)
      .Bind(2, kind)
      .Bind(3, issued_at_s)
      .Bind(4, received_at_s)
      .Bind(5, points.front().time_s)
      .Bind(6, static_cast<int64_t>(points.size()));
  if (Status s = issue.Run(); !s.ok()) return s;
  return txn.Commit();
}

StatusOr<std::vector<ForecastPointRecord>> Store::Forecast(const std::string& house_id,
                                                           const std::string& kind, int64_t from_s,
                                                           int64_t to_s) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT time_s, value_a, value_b FROM forecast_points WHERE house_id = ? AND "
                   "kind = ? AND time_s >= ? AND time_s < ? ORDER BY time_s");
  select.Bind(1, house_id).Bind(2, kind).Bind(3, from_s).Bind(4, to_s);
  std::vector<ForecastPointRecord> points;
  while (select.Step()) points.push_back({select.Int(0), select.Double(1), select.Double(2)});
  if (!select.status().ok()) return select.status();
  return points;
}

StatusOr<int64_t> Store::ForecastIssuedAt(const std::string& house_id, const std::string& kind) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT issued_at_s FROM forecast_issues WHERE house_id = ? AND kind = ? "
                   "ORDER BY id DESC LIMIT 1");
  select.Bind(1, house_id).Bind(2, kind);
  int64_t issued_at_s = 0;
  if (select.Step()) issued_at_s = select.Int(0);
  if (!select.status().ok()) return select.status();
  return issued_at_s;
}

Status Store::SaveReferences(const std::string& house_id,
                             const std::vector<ReferenceRecord>& changes, int64_t house_time_s,
                             int64_t changed_at_s) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  Statement insert(db,
                   "INSERT INTO reference_changes (house_id, room_id, reference_c, house_time_s, "
                   "changed_at_s) VALUES (?, ?, ?, ?, ?)");
  for (const ReferenceRecord& c : changes) {
    insert.Bind(1, house_id)
        .Bind(2, c.room_id)
        .Bind(3, c.reference_c)
        .Bind(4, house_time_s)
        .Bind(5, changed_at_s);
    if (Status s = insert.Run(); !s.ok()) return s;
  }
  return txn.Commit();
}

StatusOr<std::map<std::string, double>> Store::References(const std::string& house_id) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT room_id, reference_c FROM reference_changes WHERE id IN (SELECT "
                   "MAX(id) FROM reference_changes WHERE house_id = ? GROUP BY room_id)");
  select.Bind(1, house_id);
  std::map<std::string, double> references;
  while (select.Step()) references[select.Text(0)] = select.Double(1);
  if (!select.status().ok()) return select.status();
  return references;
}

StatusOr<std::map<std::string, StoredReference>> Store::ReferencesWithTimes(
    const std::string& house_id) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT room_id, reference_c, house_time_s FROM reference_changes WHERE id IN "
                   "(SELECT MAX(id) FROM reference_changes WHERE house_id = ? GROUP BY room_id)");
  select.Bind(1, house_id);
  std::map<std::string, StoredReference> references;
  while (select.Step()) references[select.Text(0)] = {select.Double(1), select.Int(2)};
  if (!select.status().ok()) return select.status();
  return references;
}

Status Store::SaveReferenceSetting(const std::string& house_id, const std::string& kind,
                                   const std::optional<std::string>& body, int64_t house_time_s,
                                   int64_t updated_at_s, const EventRecord& event) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  if (body) {
    Statement upsert(db,
                     "INSERT INTO reference_settings (house_id, kind, body, house_time_s, "
                     "updated_at_s) VALUES (?, ?, ?, ?, ?) ON CONFLICT (house_id, kind) DO UPDATE "
                     "SET body = excluded.body, house_time_s = excluded.house_time_s, "
                     "updated_at_s = excluded.updated_at_s");
    upsert.Bind(1, house_id)
        .Bind(2, kind)
        .Bind(3, *body)
        .Bind(4, house_time_s)
        .Bind(5, updated_at_s);
    if (Status s = upsert.Run(); !s.ok()) return s;
  } else {
    Statement remove(db, "DELETE FROM reference_settings WHERE house_id = ? AND kind = ?");
    remove.Bind(1, house_id).Bind(2, kind);
    if (Status s = remove.Run(); !s.ok()) return s;
  }
  Statement insert(db, "INSERT INTO events (house_id, time_s, kind, message) VALUES (?, ?, ?, ?)");
  insert.Bind(1, house_id).Bind(2, event.time_s).Bind(3, event.kind).Bind(4, event.message);
  if (Status s = insert.Run(); !s.ok()) return s;
  return txn.Commit();
}

StatusOr<std::optional<std::string>> Store::ReferenceSetting(const std::string& house_id,
                                                             const std::string& kind) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT body FROM reference_settings WHERE house_id = ? AND kind = ?");
  select.Bind(1, house_id).Bind(2, kind);
  std::optional<std::string> body;
  if (select.Step()) body = select.Text(0);
  if (!select.status().ok()) return select.status();
  return body;
}

StatusOr<std::vector<SeriesPoint>> Store::Series(const std::string& house_id,
                                                 const std::string& series, int64_t from_s,
                                                 int64_t to_s) {
  ReadLease lease(this);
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

StatusOr<std::vector<MeasurementRecord>> Store::Measurements(const std::string& house_id,
                                                             int64_t from_s, int64_t to_s) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT time_s, body, received_at_s FROM measurements WHERE house_id = ? AND "
                   "time_s >= ? AND time_s < ? ORDER BY time_s");
  select.Bind(1, house_id).Bind(2, from_s).Bind(3, to_s);
  std::vector<MeasurementRecord> records;
  while (select.Step()) records.push_back({select.Int(0), select.Text(1), {}, select.Int(2)});
  if (!select.status().ok()) return select.status();
  return records;
}

namespace {

Status InsertEvent(sqlite3* db, const std::string& house_id, const EventRecord& e) {
  Statement event(db, "INSERT INTO events (house_id, time_s, kind, message) VALUES (?, ?, ?, ?)");
  event.Bind(1, house_id).Bind(2, e.time_s).Bind(3, e.kind).Bind(4, e.message);
  return event.Run();
}

}  // namespace

Status Store::DeleteMeasurements(const std::string& house_id, int64_t from_s, int64_t to_s,
                                 const std::vector<std::string>& replaced_series,
                                 const EventRecord& event, int64_t* deleted) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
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

Status Store::Rewind(const std::string& house_id, int64_t from_s, const EventRecord& event) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  for (const char* sql : {"DELETE FROM measurements WHERE house_id = ? AND time_s >= ?",
                          "DELETE FROM series_points WHERE house_id = ? AND time_s >= ?",
                          "DELETE FROM setpoints WHERE house_id = ? AND time_s >= ?",
                          "DELETE FROM plans WHERE house_id = ? AND computed_at_s >= ?",
                          "DELETE FROM loop_states WHERE house_id = ? AND time_s >= ?",
                          "DELETE FROM events WHERE house_id = ? AND time_s >= ?",
                          "DELETE FROM series_quarters WHERE house_id = ? AND day_s >= ?"}) {
    Statement remove(db, sql);
    remove.Bind(1, house_id).Bind(2, from_s);
    if (Status s = remove.Run(); !s.ok()) return s;
  }
  if (Status s = InsertEvent(db, house_id, event); !s.ok()) return s;
  return txn.Commit();
}

Status Store::ReplaceHouse(const std::string& house_id, const std::string& house_json,
                           const EventRecord& event) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  Statement update(db, "UPDATE houses SET house_json = ? WHERE id = ?");
  update.Bind(1, house_json).Bind(2, house_id);
  if (Status s = update.Run(); !s.ok()) return s;
  if (sqlite3_changes(db) != 1) return NotFound("no house '" + house_id + "'");
  if (Status s = InsertEvent(db, house_id, event); !s.ok()) return s;
  return txn.Commit();
}

Status Store::DeleteHouse(const std::string& house_id) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  Statement house(db, "DELETE FROM houses WHERE id = ?");
  house.Bind(1, house_id);
  if (Status s = house.Run(); !s.ok()) return s;
  if (sqlite3_changes(db) != 1) return NotFound("no house '" + house_id + "'");
  for (const char* table :
       {"series_points", "measurements", "setpoints", "plans", "loop_states", "events",
        "reference_changes", "forecast_points", "forecast_issues", "reference_settings",
        "model_versions", "house_models", "fit_jobs", "series_quarters"}) {
    const std::string sql = std::string("DELETE FROM ") + table + " WHERE house_id = ?";
    Statement remove(db, sql.c_str());
    remove.Bind(1, house_id);
    if (Status s = remove.Run(); !s.ok()) return s;
  }
  return txn.Commit();
}

StatusOr<std::vector<EventRecord>> Store::Events(const std::string& house_id,
                                                 const std::string& kind, int64_t from_s,
                                                 int64_t to_s) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT time_s, kind, message FROM events WHERE house_id = ? AND kind = ? AND "
                   "time_s >= ? AND time_s < ? ORDER BY time_s, id");
  select.Bind(1, house_id).Bind(2, kind).Bind(3, from_s).Bind(4, to_s);
  std::vector<EventRecord> events;
  while (select.Step()) events.push_back({select.Int(0), select.Text(1), select.Text(2)});
  if (!select.status().ok()) return select.status();
  return events;
}

StatusOr<std::optional<std::pair<int64_t, int64_t>>> Store::SeriesTimeSpan(
    const std::string& house_id) {
  ReadLease lease(this);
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

StatusOr<int64_t> Store::CountEvents(const std::string& house_id, const std::string& kind,
                                     int64_t from_s, int64_t to_s) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT COUNT(*) FROM events WHERE house_id = ? AND kind = ? AND time_s >= ? "
                   "AND time_s < ?");
  select.Bind(1, house_id).Bind(2, kind).Bind(3, from_s).Bind(4, to_s);
  int64_t count = 0;
  if (select.Step()) count = select.Int(0);
  if (!select.status().ok()) return select.status();
  return count;
}

namespace {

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

Status Store::ThinDay(const std::string& house_id, const std::vector<std::string>& series,
                      const ThinLimits& limits, ThinReport* report) {
  *report = ThinReport();
  constexpr int64_t kNone = std::numeric_limits<int64_t>::max();
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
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

Status Store::SetMaxPageCount(int64_t pages) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  // SQLite never sets the limit below the file's current size; 0 means "no limit".
  const int64_t limit = pages > 0 ? pages : 4294967294LL;
  return writer_->Execute("PRAGMA max_page_count=" + std::to_string(limit));
}

Status Store::SaveForecastSourceSettings(const std::string& house_id,
                                         const std::string& settings_json, int64_t updated_at_s) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Statement upsert(db,
                   "INSERT INTO forecast_source_settings (house_id, settings_json, updated_at_s) "
                   "VALUES (?, ?, ?) ON CONFLICT (house_id) DO UPDATE SET "
                   "settings_json = excluded.settings_json, updated_at_s = excluded.updated_at_s");
  upsert.Bind(1, house_id).Bind(2, settings_json).Bind(3, updated_at_s);
  return upsert.Run();
}

StatusOr<std::optional<std::string>> Store::ForecastSourceSettings(const std::string& house_id) {
  ReadLease lease(this);
  Statement select(lease.get(),
                   "SELECT settings_json FROM forecast_source_settings WHERE house_id = ?");
  select.Bind(1, house_id);
  std::optional<std::string> settings;
  if (select.Step()) settings = select.Text(0);
  if (!select.status().ok()) return select.status();
  return settings;
}

namespace {

constexpr const char* kVersionColumns =
    "version, created_at_s, origin, description, window_from_s, window_to_s, house_json, "
    "accepted, reason, fit_job";

ModelVersionRecord ReadVersion(const Statement& row, bool with_report) {
  ModelVersionRecord v;
  v.version = static_cast<int>(row.Int(0));
  v.created_at_s = row.Int(1);
  v.origin = row.Text(2);
  v.description = row.Text(3);
  v.window_from_s = row.Int(4);
  v.window_to_s = row.Int(5);
  v.house_json = row.Text(6);
  v.accepted = row.Int(7) != 0;
  v.reason = row.Text(8);
  v.fit_job = row.Int(9);
  if (with_report) v.report_json = row.Text(10);
  return v;
}

constexpr const char* kJobColumns =
    "id, house_id, state, requested_by, from_s, to_s, created_at_s, started_at_s, "
    "finished_at_s, version, reason";

FitJobRecord ReadJob(const Statement& row) {
  FitJobRecord j;
  j.id = row.Int(0);
  j.house_id = row.Text(1);
  j.state = row.Text(2);
  j.requested_by = row.Text(3);
  j.from_s = row.Int(4);
  j.to_s = row.Int(5);
  j.created_at_s = row.Int(6);
  j.started_at_s = row.Int(7);
  j.finished_at_s = row.Int(8);
  j.version = static_cast<int>(row.Int(9));
  j.reason = row.Text(10);
  return j;
}

// Makes version the house's file and active version (inside the caller's transaction).
Status ActivateLocked(sqlite3* db, const std::string& house_id, int version,
                      const std::string& house_json, int64_t now_s) {
  Statement update(db, "UPDATE houses SET house_json = ? WHERE id = ?");
  update.Bind(1, house_json).Bind(2, house_id);
  if (Status s = update.Run(); !s.ok()) return s;
  if (sqlite3_changes(db) != 1) return NotFound("no house '" + house_id + "'");
  Statement upsert(
      db,
      "INSERT INTO house_models (house_id, active_version, mode, updated_at_s) "
      "VALUES (?, ?, 'active', ?) ON CONFLICT (house_id) DO UPDATE SET "
      "active_version = excluded.active_version, updated_at_s = excluded.updated_at_s");
  upsert.Bind(1, house_id).Bind(2, static_cast<int64_t>(version)).Bind(3, now_s);
  return upsert.Run();
}

}  // namespace

Status Store::AddModelVersion(const std::string& house_id, ModelVersionRecord* v, bool activate,
                              const EventRecord& event) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  // A fit that ran while its house was deleted must not leave versions of no house behind.
  StatusOr<bool> exists = HouseExists(db, house_id);
  if (!exists.ok()) return exists.status();
  if (!*exists) return NotFound("no house '" + house_id + "' (deleted)");
  Statement newest(db, "SELECT COALESCE(MAX(version), 0) FROM model_versions WHERE house_id = ?");
  newest.Bind(1, house_id);
  if (!newest.Step()) return newest.status().ok() ? Internal("no max version") : newest.status();
  v->version = static_cast<int>(newest.Int(0)) + 1;
  Statement insert(db,
                   "INSERT INTO model_versions (house_id, version, created_at_s, origin, "
                   "description, window_from_s, window_to_s, house_json, report_json, accepted, "
                   "reason, fit_job) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.Bind(1, house_id)
      .Bind(2, static_cast<int64_t>(v->version))
      .Bind(3, v->created_at_s)
      .Bind(4, v->origin)
      .Bind(5, v->description)
      .Bind(6, v->window_from_s)
      .Bind(7, v->window_to_s)
      .Bind(8, v->house_json)
      .Bind(9, v->report_json.empty() ? std::string("{}") : v->report_json)
      .Bind(10, static_cast<int64_t>(v->accepted ? 1 : 0))
      .Bind(11, v->reason)
      .Bind(12, v->fit_job);
  if (Status s = insert.Run(); !s.ok()) return s;
  if (activate) {
    if (Status s = ActivateLocked(db, house_id, v->version, v->house_json, v->created_at_s);
        !s.ok()) {
      return s;
    }
  }
  if (Status s = InsertEvent(db, house_id, event); !s.ok()) return s;
  return txn.Commit();
}

Status Store::ActivateModelVersion(const std::string& house_id, int version,
                                   const EventRecord& event) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  Statement select(db, "SELECT house_json FROM model_versions WHERE house_id = ? AND version = ?");
  select.Bind(1, house_id).Bind(2, static_cast<int64_t>(version));
  if (!select.Step()) {
    if (!select.status().ok()) return select.status();
    return NotFound("house '" + house_id + "' has no model version " + std::to_string(version));
  }
  const std::string house_json = select.Text(0);
  if (Status s = ActivateLocked(db, house_id, version, house_json, event.time_s); !s.ok()) {
    return s;
  }
  if (Status s = InsertEvent(db, house_id, event); !s.ok()) return s;
  return txn.Commit();
}

StatusOr<std::vector<ModelVersionRecord>> Store::ModelVersions(const std::string& house_id,
                                                               bool with_reports) {
  ReadLease lease(this);
  const std::string sql = std::string("SELECT ") + kVersionColumns +
                          (with_reports ? ", report_json" : "") +
                          " FROM model_versions WHERE house_id = ? ORDER BY version";
  Statement select(lease.get(), sql.c_str());
  select.Bind(1, house_id);
  std::vector<ModelVersionRecord> versions;
  while (select.Step()) versions.push_back(ReadVersion(select, with_reports));
  if (!select.status().ok()) return select.status();
  return versions;
}

StatusOr<std::optional<ModelVersionRecord>> Store::ModelVersion(const std::string& house_id,
                                                                int version) {
  ReadLease lease(this);
  const std::string sql = std::string("SELECT ") + kVersionColumns +
                          ", report_json FROM model_versions WHERE house_id = ? AND version = ?";
  Statement select(lease.get(), sql.c_str());
  select.Bind(1, house_id).Bind(2, static_cast<int64_t>(version));
  std::optional<ModelVersionRecord> v;
  if (select.Step()) v = ReadVersion(select, true);
  if (!select.status().ok()) return select.status();
  return v;
}

StatusOr<HouseModelRecord> Store::HouseModel(const std::string& house_id) {
  ReadLease lease(this);
  Statement select(
      lease.get(),
      "SELECT active_version, mode, updated_at_s FROM house_models WHERE house_id = ?");
  select.Bind(1, house_id);
  HouseModelRecord m;
  if (select.Step()) {
    m.active_version = static_cast<int>(select.Int(0));
    m.mode = select.Text(1);
    m.updated_at_s = select.Int(2);
  }
  if (!select.status().ok()) return select.status();
  return m;
}

Status Store::SetHouseMode(const std::string& house_id, const std::string& mode,
                           int64_t updated_at_s, const EventRecord& event) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  Statement upsert(db,
                   "INSERT INTO house_models (house_id, active_version, mode, updated_at_s) "
                   "VALUES (?, 0, ?, ?) ON CONFLICT (house_id) DO UPDATE SET "
                   "mode = excluded.mode, updated_at_s = excluded.updated_at_s");
  upsert.Bind(1, house_id).Bind(2, mode).Bind(3, updated_at_s);
  if (Status s = upsert.Run(); !s.ok()) return s;
  if (Status s = InsertEvent(db, house_id, event); !s.ok()) return s;
  return txn.Commit();
}

Status Store::AddFitJob(FitJobRecord* job) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Statement insert(db,
                   "INSERT INTO fit_jobs (house_id, state, requested_by, from_s, to_s, "
                   "created_at_s, started_at_s, finished_at_s, version, reason) "
                   "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.Bind(1, job->house_id)
      .Bind(2, job->state)
      .Bind(3, job->requested_by)
      .Bind(4, job->from_s)
      .Bind(5, job->to_s)
      .Bind(6, job->created_at_s)
      .Bind(7, job->started_at_s)
      .Bind(8, job->finished_at_s)
      .Bind(9, static_cast<int64_t>(job->version))
      .Bind(10, job->reason);
  if (Status s = insert.Run(); !s.ok()) return s;
  job->id = sqlite3_last_insert_rowid(db);
  return Status::Ok();
}

Status Store::UpdateFitJob(const FitJobRecord& job) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Statement update(db,
                   "UPDATE fit_jobs SET state = ?, started_at_s = ?, finished_at_s = ?, "
                   "version = ?, reason = ? WHERE id = ?");
  update.Bind(1, job.state)
      .Bind(2, job.started_at_s)
      .Bind(3, job.finished_at_s)
      .Bind(4, static_cast<int64_t>(job.version))
      .Bind(5, job.reason)
      .Bind(6, job.id);
  return update.Run();
}

StatusOr<std::optional<FitJobRecord>> Store::FitJob(const std::string& house_id, int64_t id) {
  ReadLease lease(this);
  const std::string sql =
      std::string("SELECT ") + kJobColumns + " FROM fit_jobs WHERE house_id = ? AND id = ?";
  Statement select(lease.get(), sql.c_str());
  select.Bind(1, house_id).Bind(2, id);
  std::optional<FitJobRecord> job;
  if (select.Step()) job = ReadJob(select);
  if (!select.status().ok()) return select.status();
  return job;
}

StatusOr<std::vector<FitJobRecord>> Store::FitJobs(const std::string& house_id, int limit) {
  ReadLease lease(this);
  const std::string sql = std::string("SELECT ") + kJobColumns +
                          " FROM fit_jobs WHERE house_id = ? ORDER BY id DESC LIMIT ?";
  Statement select(lease.get(), sql.c_str());
  select.Bind(1, house_id).Bind(2, static_cast<int64_t>(limit));
  std::vector<FitJobRecord> jobs;
  while (select.Step()) jobs.push_back(ReadJob(select));
  if (!select.status().ok()) return select.status();
  return jobs;
}

Status Store::FailUnfinishedFitJobs(int64_t now_s, const std::string& reason, int* marked) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sqlite3* db = writer_->handle();
  Statement update(db,
                   "UPDATE fit_jobs SET state = 'failed', finished_at_s = ?, reason = ? "
                   "WHERE state IN ('queued', 'running')");
  update.Bind(1, now_s).Bind(2, reason);
  if (Status s = update.Run(); !s.ok()) return s;
  *marked = sqlite3_changes(db);
  return Status::Ok();
}

}  // namespace heatmpc::db
