#include "db/database.h"

#include <sqlite3.h>

#include <filesystem>
#include <fstream>

namespace heatmpc::db {
namespace {

// Each entry moves the schema from version i to i + 1. Append only: a released migration
// never changes, so every database can be brought forward from any older version.
const std::vector<std::string>& Migrations() {
  static const std::vector<std::string> migrations = {
      // 1: houses known to this server, with their house file.
      "CREATE TABLE houses ("
      "  id TEXT PRIMARY KEY,"
      "  house_json TEXT NOT NULL,"
      "  created_at_s INTEGER NOT NULL)",
      // 2: everything a house receives and decides, each row with its time (docs/service.md).
      // series_points is the narrow history table: its primary key is the (house, series,
      // time) index that range queries use.
      "CREATE TABLE series_points ("
      "  house_id TEXT NOT NULL, series TEXT NOT NULL, time_s INTEGER NOT NULL,"
      "  value REAL NOT NULL, PRIMARY KEY (house_id, series, time_s)) WITHOUT ROWID;"
      "CREATE TABLE measurements ("
      "  house_id TEXT NOT NULL, time_s INTEGER NOT NULL, received_at_s INTEGER NOT NULL,"
      "  body TEXT NOT NULL, PRIMARY KEY (house_id, time_s)) WITHOUT ROWID;"
      "CREATE TABLE setpoints ("
      "  house_id TEXT NOT NULL, time_s INTEGER NOT NULL, valid_until_s INTEGER NOT NULL,"
      "  computed_at_s INTEGER NOT NULL, heat_pump_on INTEGER NOT NULL,"
      "  supply_temperature_k REAL NOT NULL, valves_open TEXT NOT NULL, source TEXT NOT NULL,"
      "  reason TEXT NOT NULL, stale INTEGER NOT NULL, solve_time_ms REAL NOT NULL,"
      "  PRIMARY KEY (house_id, time_s)) WITHOUT ROWID;"
      "CREATE TABLE plans ("
      "  house_id TEXT NOT NULL, computed_at_s INTEGER NOT NULL, body TEXT NOT NULL,"
      "  PRIMARY KEY (house_id, computed_at_s)) WITHOUT ROWID;"
      "CREATE TABLE loop_states ("
      "  house_id TEXT NOT NULL, time_s INTEGER NOT NULL, saved_at_s INTEGER NOT NULL,"
      "  state TEXT NOT NULL, PRIMARY KEY (house_id, time_s)) WITHOUT ROWID;"
      "CREATE TABLE events ("
      "  id INTEGER PRIMARY KEY, house_id TEXT NOT NULL, time_s INTEGER NOT NULL,"
      "  kind TEXT NOT NULL, message TEXT NOT NULL);"
      "CREATE INDEX events_by_house_kind_time ON events (house_id, kind, time_s);"
      "CREATE TABLE reference_changes ("
      "  id INTEGER PRIMARY KEY, house_id TEXT NOT NULL, room_id TEXT NOT NULL,"
      "  reference_c REAL NOT NULL, house_time_s INTEGER NOT NULL,"
      "  changed_at_s INTEGER NOT NULL);"
      "CREATE INDEX reference_changes_by_house ON reference_changes (house_id, room_id, id);"
      "CREATE TABLE forecast_points ("
      "  house_id TEXT NOT NULL, kind TEXT NOT NULL, time_s INTEGER NOT NULL,"
      "  value_a REAL NOT NULL, value_b REAL NOT NULL,"
      "  PRIMARY KEY (house_id, kind, time_s)) WITHOUT ROWID;"
      "CREATE TABLE forecast_issues ("
      "  id INTEGER PRIMARY KEY, house_id TEXT NOT NULL, kind TEXT NOT NULL,"
      "  issued_at_s INTEGER NOT NULL, received_at_s INTEGER NOT NULL,"
      "  first_time_s INTEGER NOT NULL, point_count INTEGER NOT NULL)",
      // 3: a house's forecast-source settings as PUT .../forecast-sources set them (they
      // override the house file's section; docs/home-automation.md).
      "CREATE TABLE forecast_source_settings ("
      "  house_id TEXT PRIMARY KEY, settings_json TEXT NOT NULL, updated_at_s INTEGER NOT NULL)",
      // 4: a house's weekly reference schedule and its away override (kind "schedule" or
      // "away"), each as its API JSON, as the last PUT set them (docs/schedules.md). Every
      // change is also an event (schedule_set, away_set, away_cleared) with the body.
      "CREATE TABLE reference_settings ("
      "  house_id TEXT NOT NULL, kind TEXT NOT NULL, body TEXT NOT NULL,"
      "  house_time_s INTEGER NOT NULL, updated_at_s INTEGER NOT NULL,"
      "  PRIMARY KEY (house_id, kind))",
      // 5: model versions (docs/identification.md): every house file a house ran with and
      // every fit, with origin, validation report and verdict; which one is active and
      // whether the house is in shadow or active mode; and the fit jobs.
      "CREATE TABLE model_versions ("
      "  house_id TEXT NOT NULL, version INTEGER NOT NULL, created_at_s INTEGER NOT NULL,"
      "  origin TEXT NOT NULL, description TEXT NOT NULL, window_from_s INTEGER NOT NULL,"
      "  window_to_s INTEGER NOT NULL, house_json TEXT NOT NULL, report_json TEXT NOT NULL,"
      "  accepted INTEGER NOT NULL, reason TEXT NOT NULL, fit_job INTEGER NOT NULL,"
      "  PRIMARY KEY (house_id, version));"
      "CREATE TABLE house_models ("
      "  house_id TEXT PRIMARY KEY, active_version INTEGER NOT NULL, mode TEXT NOT NULL,"
      "  updated_at_s INTEGER NOT NULL);"
      "CREATE TABLE fit_jobs ("
      "  id INTEGER PRIMARY KEY, house_id TEXT NOT NULL, state TEXT NOT NULL,"
      "  requested_by TEXT NOT NULL, from_s INTEGER NOT NULL, to_s INTEGER NOT NULL,"
      "  created_at_s INTEGER NOT NULL, started_at_s INTEGER NOT NULL,"
      "  finished_at_s INTEGER NOT NULL, version INTEGER NOT NULL, reason TEXT NOT NULL);"
      "CREATE INDEX fit_jobs_by_house ON fit_jobs (house_id, id)",
      // 6: retention (docs/service.md, "Retention"). History older than the retention window
      // is thinned to one row per (house, series, day): "quarters" packs the day's 96
      // quarter-hour means and point counts (layouts in db/store.cc, EncodeQuarters).
      "CREATE TABLE series_quarters ("
      "  house_id TEXT NOT NULL, series TEXT NOT NULL, day_s INTEGER NOT NULL,"
      "  quarters BLOB NOT NULL, PRIMARY KEY (house_id, series, day_s)) WITHOUT ROWID",
      // 7: a house's newest forecast issue of a kind (Store::ForecastIssuedAt, read at every
      // house's restore) was a scan past every other house's issues: start-up grew with the
      // square of the houses (docs/scaling.md, 241 s for 10 000 houses, 55 s with this).
      "CREATE INDEX forecast_issues_by_house_kind ON forecast_issues (house_id, kind, id)",
  };
  return migrations;
}

std::string QueryText(sqlite3* db, const char* sql) {
  sqlite3_stmt* stmt = nullptr;
  std::string value;
  if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) == SQLITE_OK &&
      sqlite3_step(stmt) == SQLITE_ROW) {
    const unsigned char* text = sqlite3_column_text(stmt, 0);
    if (text != nullptr) value = reinterpret_cast<const char*>(text);
  }
  sqlite3_finalize(stmt);
  return value;
}

}  // namespace

namespace {

Status CheckIsOurs(sqlite3* handle, const std::string& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (error || size == 0) return Status::Ok();  // a new database
  char header[16] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(header, sizeof header);
  if (!in || std::string(header, sizeof header) != std::string("SQLite format 3\0", 16)) {
    return FailedPrecondition("'" + path +
                              "' is not an SQLite database; heatmpc will not touch it (move it "
                              "away or choose another --data-dir)");
  }
  const std::string version = QueryText(handle, "PRAGMA user_version");
  if (version.empty()) {
    return FailedPrecondition("cannot read '" + path + "': " + sqlite3_errmsg(handle));
  }
  const std::string tables = QueryText(handle, "SELECT count(*) FROM sqlite_master");
  if (std::stoi(version) == 0 && !tables.empty() && std::stoi(tables) > 0) {
    return FailedPrecondition("'" + path +
                              "' is an SQLite database of another program (tables, no heatmpc "
                              "schema); heatmpc will not touch it");
  }
  if (std::stoi(version) > Database::LatestSchemaVersion()) {
    return FailedPrecondition(
        "'" + path + "' has heatmpc schema version " + version + ", newer than this build's " +
        std::to_string(Database::LatestSchemaVersion()) + "; run the heatmpc that wrote it");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<std::unique_ptr<Database>> Database::Open(const std::string& path) {
  sqlite3* handle = nullptr;
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(path.c_str(), &handle, flags, nullptr) != SQLITE_OK) {
    std::string message = handle ? sqlite3_errmsg(handle) : "out of memory";
    sqlite3_close(handle);
    return Unavailable("cannot open database '" + path + "': " + message);
  }
  std::unique_ptr<Database> db(new Database(handle));
  sqlite3_busy_timeout(handle, 5000);
  // Before anything writes (even the WAL pragma changes the file header): a file that is not
  // SQLite, a SQLite database of another program, or one of a newer heatmpc is refused and
  // left exactly as it was.
  if (path != ":memory:") {
    if (Status s = CheckIsOurs(handle, path); !s.ok()) return s;
  }
  // WAL lets readers proceed while a writer commits; FULL makes every commit durable
  // across power loss (an acknowledged write must survive), at the cost of an fsync.
  for (const char* pragma :
       {"PRAGMA journal_mode=WAL", "PRAGMA synchronous=FULL", "PRAGMA foreign_keys=ON"}) {
    if (Status s = db->Execute(pragma); !s.ok()) return s;
  }
  if (Status s = db->Migrate(); !s.ok()) return s;
  return db;
}

Database::~Database() { sqlite3_close(db_); }

int Database::LatestSchemaVersion() { return static_cast<int>(Migrations().size()); }

int Database::schema_version() const { return std::stoi(QueryText(db_, "PRAGMA user_version")); }

std::string Database::journal_mode() const { return QueryText(db_, "PRAGMA journal_mode"); }

Status Database::Execute(const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    std::string message = error ? error : "unknown error";
    sqlite3_free(error);
    return Internal("sqlite: " + message);
  }
  return Status::Ok();
}

Status Database::Migrate() {
  const auto& migrations = Migrations();
  for (int version = schema_version(); version < static_cast<int>(migrations.size()); ++version) {
    // Each migration and its version bump commit together or not at all.
    const std::string sql = "BEGIN IMMEDIATE;" + migrations[version] +
                            ";PRAGMA user_version=" + std::to_string(version + 1) + ";COMMIT;";
    if (Status s = Execute(sql); !s.ok()) {
      Execute("ROLLBACK");
      return Internal("migration " + std::to_string(version + 1) + " failed: " + s.message());
    }
  }
  return Status::Ok();
}

}  // namespace heatmpc::db
