// The SQLite StepStore (db/step_store.h).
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

std::string ValvesText(const std::vector<bool>& valves) {
  std::string text;
  for (bool open : valves) text.push_back(open ? '1' : '0');
  return text;
}

}  // namespace

Status SqliteStepStore::SaveStep(const std::string& house_id, const StepRecord& step,
                                 const SampleBatch* samples) {
  Connections::Writer writer(*connections_);
  sqlite3* db = writer.get();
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

StatusOr<std::optional<LoopStateRecord>> SqliteStepStore::LatestLoopState(
    const std::string& house_id) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT time_s, saved_at_s, state FROM loop_states WHERE house_id = ? "
                   "ORDER BY time_s DESC LIMIT 1");
  select.Bind(1, house_id);
  std::optional<LoopStateRecord> record;
  if (select.Step()) record = LoopStateRecord{select.Int(0), select.Int(1), select.Text(2)};
  if (!select.status().ok()) return select.status();
  return record;
}

StatusOr<std::optional<int64_t>> SqliteStepStore::StepComputedAt(const std::string& house_id,
                                                                 int64_t time_s) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT computed_at_s FROM setpoints WHERE house_id = ? AND time_s = ?");
  select.Bind(1, house_id).Bind(2, time_s);
  std::optional<int64_t> computed_at_s;
  if (select.Step()) computed_at_s = select.Int(0);
  if (!select.status().ok()) return select.status();
  return computed_at_s;
}

StatusOr<std::vector<EventRecord>> SqliteStepStore::Events(const std::string& house_id,
                                                           const std::string& kind, int64_t from_s,
                                                           int64_t to_s) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT time_s, kind, message FROM events WHERE house_id = ? AND kind = ? AND "
                   "time_s >= ? AND time_s < ? ORDER BY time_s, id");
  select.Bind(1, house_id).Bind(2, kind).Bind(3, from_s).Bind(4, to_s);
  std::vector<EventRecord> events;
  while (select.Step()) events.push_back({select.Int(0), select.Text(1), select.Text(2)});
  if (!select.status().ok()) return select.status();
  return events;
}

StatusOr<int64_t> SqliteStepStore::CountEvents(const std::string& house_id, const std::string& kind,
                                               int64_t from_s, int64_t to_s) {
  Connections::Reader lease(*connections_);
  Statement select(lease.get(),
                   "SELECT COUNT(*) FROM events WHERE house_id = ? AND kind = ? AND time_s >= ? "
                   "AND time_s < ?");
  select.Bind(1, house_id).Bind(2, kind).Bind(3, from_s).Bind(4, to_s);
  int64_t count = 0;
  if (select.Step()) count = select.Int(0);
  if (!select.status().ok()) return select.status();
  return count;
}

}  // namespace heatmpc::db::sqlite
