#pragma once
// The service's wire format out: core values to the REST bodies of docs/api.md (C, UTC times with
// Z), as served over REST and MQTT and as samples are stored.

#include <nlohmann/json.hpp>

#include "core/kpis/kpis.h"
#include "service/house_runtime.h"

namespace heatmpc::service {

// The setpoints a read serves at wall-clock now_s (ServedSetpoints: stale judged now).
nlohmann::json SetpointsJson(const HouseSnapshot& snapshot, const HouseConfig& house,
                             int64_t now_s);
// {"status": "following" | "not_following", "actuators": [{"actuator": "valve:0.7",
// "since": ISO-8601, "reason": "..."}]}: only the actuators judged not following.
nlohmann::json FollowingJson(const FollowingState& following);
// computed_wall_s: the wall clock the plan was computed (0 = unknown: computed_at null).
nlohmann::json BudgetJson(const std::optional<BudgetPlan>& plan, int64_t computed_wall_s);
nlohmann::json StateJson(const HouseSnapshot& snapshot, const HouseConfig& house);
nlohmann::json ReferencesJson(const HouseSnapshot& snapshot, const HouseConfig& house);
// GET .../schedule: {"time_zone": "Europe/Copenhagen", "rooms": {...}, "away": {...} | null}
// (docs/schedules.md).
nlohmann::json ScheduleResourceJson(const HouseSnapshot& snapshot, const HouseConfig& house);

// KPIs (GET .../kpis and `heatmpc simulate --json`; docs/kpis.md). Figures that need data
// the window did not have are null, never 0: comfort figures without room data, energy
// and cost without electric power.
nlohmann::json KpisJson(const Kpis& kpis, const HouseConfig& house);

// The normalised JSON of a sample (UTC time, C), as stored and as parsed back at restart.
nlohmann::json MeasurementToJson(const Measurement& sample, const HouseConfig& house);

}  // namespace heatmpc::service
