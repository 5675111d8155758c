#pragma once
// The wire format of reference schedules and the away override (issue 16, item 11;
// docs/schedules.md), in and out. As wire_input.h: C on the wire, K in the core types; the
// first problem is a Status with field() the JSON pointer to blame and reason() a short
// code; nothing here touches storage.
//
// Schedule (PUT .../schedule, `heatmpc simulate --schedule FILE`, stored as given back by
// ScheduleJson):
//   {"rooms": {"0.1": [{"days": ["mon", "tue"], "time": "06:30", "reference_c": 21.0}, ...]}}
// a room absent from "rooms" has no schedule; "time" is the house's local time (Europe/
// Copenhagen). Away (PUT .../away):
//   {"until": "2021-01-08T15:00:00Z", "reference_c": 17.0, "rooms": ["0.1", "0.2"]}
// "rooms" is optional (absent: every room). References inside the house's comfort range.

#include <nlohmann/json.hpp>

#include "core/common/status.h"
#include "core/house/house.h"
#include "core/signals/reference_schedule.h"

namespace heatmpc::service {

// The most switch points one room may have (a week of quarter-hour changes is 672).
inline constexpr size_t kMaxSwitchPointsPerRoom = 700;

// Fills schedule->rooms (one list per house room); schedule->away is left as it was.
Status ParseSchedule(const nlohmann::json& body, const HouseConfig& house,
                     ReferenceSchedule* schedule);
Status ParseAway(const nlohmann::json& body, const HouseConfig& house, AwayOverride* away);

// The schedule's rooms in the form ParseSchedule reads (rooms without points left out).
nlohmann::json ScheduleJson(const ReferenceSchedule& schedule, const HouseConfig& house);
nlohmann::json AwayJson(const AwayOverride& away, const HouseConfig& house);

}  // namespace heatmpc::service
