// The SQLite ForecastStore (db/forecast_store.h).
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "db/sqlite/shared.h"
#include "db/sqlite/stores.h"
#include "db/statement.h"

namespace heatmpc::db::sqlite {
Status SqliteForecastStore::ReplaceForecast(const std::string& house_id, const std::string& kind,
                                            int64_t issued_at_s, int64_t received_at_s,
                                            const std::vector<ForecastPointRecord>& points) {
  if (points.empty()) return InvalidArgument("a forecast needs at least one point");
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

StatusOr<std::vector<ForecastPointRecord>> SqliteForecastStore::Forecast(
    const std::string& house_id, const std::string& kind, int64_t from_s, int64_t to_s) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT time_s, value_a, value_b FROM forecast_points WHERE house_id = ? AND "
                   "kind = ? AND time_s >= ? AND time_s < ? ORDER BY time_s");
  select.Bind(1, house_id).Bind(2, kind).Bind(3, from_s).Bind(4, to_s);
  std::vector<ForecastPointRecord> points;
  while (select.Step()) points.push_back({select.Int(0), select.Double(1), select.Double(2)});
  if (!select.status().ok()) return select.status();
  return points;
}

StatusOr<int64_t> SqliteForecastStore::ForecastIssuedAt(const std::string& house_id,
                                                        const std::string& kind) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT issued_at_s FROM forecast_issues WHERE house_id = ? AND kind = ? "
                   "ORDER BY id DESC LIMIT 1");
  select.Bind(1, house_id).Bind(2, kind);
  int64_t issued_at_s = 0;
  if (select.Step()) issued_at_s = select.Int(0);
  if (!select.status().ok()) return select.status();
  return issued_at_s;
}

Status SqliteForecastStore::SaveReferences(const std::string& house_id,
                                           const std::vector<ReferenceRecord>& changes,
                                           int64_t house_time_s, int64_t changed_at_s) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

StatusOr<std::map<std::string, double>> SqliteForecastStore::References(
    const std::string& house_id) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT room_id, reference_c FROM reference_changes WHERE id IN (SELECT "
                   "MAX(id) FROM reference_changes WHERE house_id = ? GROUP BY room_id)");
  select.Bind(1, house_id);
  std::map<std::string, double> references;
  while (select.Step()) references[select.Text(0)] = select.Double(1);
  if (!select.status().ok()) return select.status();
  return references;
}

StatusOr<std::map<std::string, StoredReference>> SqliteForecastStore::ReferencesWithTimes(
    const std::string& house_id) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT room_id, reference_c, house_time_s FROM reference_changes WHERE id IN "
                   "(SELECT MAX(id) FROM reference_changes WHERE house_id = ? GROUP BY room_id)");
  select.Bind(1, house_id);
  std::map<std::string, StoredReference> references;
  while (select.Step()) references[select.Text(0)] = {select.Double(1), select.Int(2)};
  if (!select.status().ok()) return select.status();
  return references;
}

Status SqliteForecastStore::SaveReferenceSetting(const std::string& house_id,
                                                 const std::string& kind,
                                                 const std::optional<std::string>& body,
                                                 int64_t house_time_s, int64_t updated_at_s,
                                                 const EventRecord& event) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

StatusOr<std::optional<std::string>> SqliteForecastStore::ReferenceSetting(
    const std::string& house_id, const std::string& kind) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT body FROM reference_settings WHERE house_id = ? AND kind = ?");
  select.Bind(1, house_id).Bind(2, kind);
  std::optional<std::string> body;
  if (select.Step()) body = select.Text(0);
  if (!select.status().ok()) return select.status();
  return body;
}

}  // namespace heatmpc::db::sqlite
