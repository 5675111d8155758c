// The SQLite HouseStore (db/house_store.h).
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

// Whether the house has a row (inside the caller's transaction).
StatusOr<bool> HouseExists(sqlite3* db, const std::string& house_id) {
  Statement exists(db, "SELECT 1 FROM houses WHERE id = ?");
  exists.Bind(1, house_id);
  if (exists.Step()) return true;
  if (!exists.status().ok()) return exists.status();
  return false;
}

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

Status SqliteHouseStore::CreateHouse(const StoredHouse& house) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

StatusOr<std::vector<StoredHouse>> SqliteHouseStore::Houses() {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(), "SELECT id, house_json, created_at_s FROM houses ORDER BY id");
  std::vector<StoredHouse> houses;
  while (select.Step()) houses.push_back({select.Text(0), select.Text(1), select.Int(2)});
  if (!select.status().ok()) return select.status();
  return houses;
}

Status SqliteHouseStore::ReplaceHouse(const std::string& house_id, const std::string& house_json,
                                      const EventRecord& event) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
  Transaction txn(db);
  if (!txn.status().ok()) return txn.status();
  Statement update(db, "UPDATE houses SET house_json = ? WHERE id = ?");
  update.Bind(1, house_json).Bind(2, house_id);
  if (Status s = update.Run(); !s.ok()) return s;
  if (sqlite3_changes(db) != 1) return NotFound("no house '" + house_id + "'");
  if (Status s = InsertEvent(db, house_id, event); !s.ok()) return s;
  return txn.Commit();
}

Status SqliteHouseStore::DeleteHouse(const std::string& house_id) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

Status SqliteHouseStore::Rewind(const std::string& house_id, int64_t from_s,
                                const EventRecord& event) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

Status SqliteHouseStore::SaveForecastSourceSettings(const std::string& house_id,
                                                    const std::string& settings_json,
                                                    int64_t updated_at_s) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
  Statement upsert(db,
                   "INSERT INTO forecast_source_settings (house_id, settings_json, updated_at_s) "
                   "VALUES (?, ?, ?) ON CONFLICT (house_id) DO UPDATE SET "
                   "settings_json = excluded.settings_json, updated_at_s = excluded.updated_at_s");
  upsert.Bind(1, house_id).Bind(2, settings_json).Bind(3, updated_at_s);
  return upsert.Run();
}

StatusOr<std::optional<std::string>> SqliteHouseStore::ForecastSourceSettings(
    const std::string& house_id) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT settings_json FROM forecast_source_settings WHERE house_id = ?");
  select.Bind(1, house_id);
  std::optional<std::string> settings;
  if (select.Step()) settings = select.Text(0);
  if (!select.status().ok()) return select.status();
  return settings;
}

Status SqliteHouseStore::AddModelVersion(const std::string& house_id, ModelVersionRecord* v,
                                         bool activate, const EventRecord& event) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

Status SqliteHouseStore::ActivateModelVersion(const std::string& house_id, int version,
                                              const EventRecord& event) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

StatusOr<std::vector<ModelVersionRecord>> SqliteHouseStore::ModelVersions(
    const std::string& house_id, bool with_reports) {
  Connections::Reader lease(*connections_);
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

StatusOr<std::optional<ModelVersionRecord>> SqliteHouseStore::ModelVersion(
    const std::string& house_id, int version) {
  Connections::Reader lease(*connections_);
  const std::string sql = std::string("SELECT ") + kVersionColumns +
                          ", report_json FROM model_versions WHERE house_id = ? AND version = ?";
  Statement select(lease.get(), sql.c_str());
  select.Bind(1, house_id).Bind(2, static_cast<int64_t>(version));
  std::optional<ModelVersionRecord> v;
  if (select.Step()) v = ReadVersion(select, true);
  if (!select.status().ok()) return select.status();
  return v;
}

StatusOr<HouseModelRecord> SqliteHouseStore::HouseModel(const std::string& house_id) {
  Connections::Reader lease(*connections_);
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

Status SqliteHouseStore::SetHouseMode(const std::string& house_id, const std::string& mode,
                                      int64_t updated_at_s, const EventRecord& event) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

Status SqliteHouseStore::AddFitJob(FitJobRecord* job) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

Status SqliteHouseStore::UpdateFitJob(const FitJobRecord& job) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

StatusOr<std::optional<FitJobRecord>> SqliteHouseStore::FitJob(const std::string& house_id,
                                                               int64_t id) {
  Connections::Reader lease(*connections_);
  const std::string sql =
      std::string("SELECT ") + kJobColumns + " FROM fit_jobs WHERE house_id = ? AND id = ?";
  Statement select(lease.get(), sql.c_str());
  select.Bind(1, house_id).Bind(2, id);
  std::optional<FitJobRecord> job;
  if (select.Step()) job = ReadJob(select);
  if (!select.status().ok()) return select.status();
  return job;
}

StatusOr<std::vector<FitJobRecord>> SqliteHouseStore::FitJobs(const std::string& house_id,
                                                              int limit) {
  Connections::Reader lease(*connections_);
  const std::string sql = std::string("SELECT ") + kJobColumns +
                          " FROM fit_jobs WHERE house_id = ? ORDER BY id DESC LIMIT ?";
  Statement select(lease.get(), sql.c_str());
  select.Bind(1, house_id).Bind(2, static_cast<int64_t>(limit));
  std::vector<FitJobRecord> jobs;
  while (select.Step()) jobs.push_back(ReadJob(select));
  if (!select.status().ok()) return select.status();
  return jobs;
}

Status SqliteHouseStore::FailUnfinishedFitJobs(int64_t now_s, const std::string& reason,
                                               int* marked) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
  Statement update(db,
                   "UPDATE fit_jobs SET state = 'failed', finished_at_s = ?, reason = ? "
                   "WHERE state IN ('queued', 'running')");
  update.Bind(1, now_s).Bind(2, reason);
  if (Status s = update.Run(); !s.ok()) return s;
  *marked = sqlite3_changes(db);
  return Status::Ok();
}

}  // namespace heatmpc::db::sqlite
