#pragma once
// Weekly room reference schedules and the "away until" override (issue 16, item 11).
//
// A room's schedule is a weekly list of switch points: on the given weekdays, at a local
// time of day, the room's reference becomes reference_k and holds until the next switch
// point (which may be on a later day; the week wraps). Local time is the house's, and
// every house is in Denmark today (the prices, tariffs and the synthetic winter all use
// Danish time), so the one time zone is Europe/Copenhagen by its fixed EU rule: CET
// (UTC+1), and CEST (UTC+2) from 01:00 UTC on the last Sunday of March to 01:00 UTC on the
// last Sunday of October. A switch point in the hour skipped in spring happens at the
// first instant after it; one in the hour repeated in autumn happens once, the first time.
//
// What is in force for a room at time t, first match wins:
//   1. the away override, while t < until_s, for the rooms it covers;
//   2. the manual reference (PUT .../references), from when it was set until the room's
//      next scheduled switch point: a person turning a room up in the evening gets it until
//      the night setback, and the schedule takes over again from there;
//   3. the schedule's switch point in force;
//   4. the manual reference (a room without a schedule keeps it indefinitely, as before).
//
// Everything here is a plain value and pure functions of it, so the server, the simulator
// and the tests evaluate the same thing. Thread-safety: values; functions are reentrant.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/problems.h"
#include "core/common/status.h"

namespace heatmpc {

// Weekdays as bits in ISO order: bit 0 = Monday ... bit 6 = Sunday.
inline constexpr int kEveryWeekday = 0x7f;

struct ScheduleSwitch {
  int weekdays = 0;          // bit d set: the switch happens on weekday d (0 = Monday)
  int minute_of_day = 0;     // local time of day, 0..1439
  double reference_k = 0.0;  // the reference from then on, K
};

struct AwayOverride {
  int64_t until_s = 0;       // the override ends here (exclusive), UTC s
  double reference_k = 0.0;  // K
  std::vector<int> rooms;    // house-order indices it covers; empty = every room
  bool Covers(int room) const;
};

// A reference set by hand, and the house time it was set at.
struct ManualReference {
  double reference_k = 0.0;
  int64_t set_s = 0;
};

struct ReferenceSchedule {
  // One list per room, house order; an empty list (or a short vector) means the room has
  // no schedule and keeps its manual reference. Order inside a list does not matter.
  std::vector<std::vector<ScheduleSwitch>> rooms;
  std::optional<AwayOverride> away;

  // Whether nothing is scheduled: no switch point in any room and no away override.
  bool empty() const;
};

// Copenhagen's offset from UTC at utc_s, s (3600 or 7200).
int64_t CopenhagenUtcOffsetS(int64_t utc_s);
// The same Copenhagen wall-clock time `days` days from utc_s (negative: earlier), UTC s:
// 23 or 25 h a day across a clock change. A time in the hour repeated in autumn maps to its
// first instance; one in the hour skipped in spring an hour later.
int64_t ShiftCopenhagenDays(int64_t utc_s, int64_t days);

// The switch point of one room's list in force at time_s: since when (UTC s, the latest
// switch at or before time_s) and its reference. nullopt for an empty list.
struct ScheduledReference {
  int64_t since_s = 0;
  double reference_k = 0.0;
};
std::optional<ScheduledReference> ScheduledReferenceAt(const std::vector<ScheduleSwitch>& points,
                                                       int64_t time_s);

// The reference in force for every room at time_s (rules 1-4 above), K, house order.
// manual has one entry per room.
std::vector<double> ReferencesInForce(const ReferenceSchedule& schedule,
                                      const std::vector<ManualReference>& manual, int64_t time_s);

// The references in force at start_s + j * period_s for j = 0..count-1: entry [j][room].
std::vector<std::vector<double>> ReferenceTrajectory(const ReferenceSchedule& schedule,
                                                     const std::vector<ManualReference>& manual,
                                                     int64_t start_s, int64_t period_s, int count);

// Structural checks (room count, weekdays, time of day, finite references, one switch
// point per room, weekday and time): every problem, each named by a pointer into the
// struct with rooms by house-order index ("/rooms/0/1/minute_of_day", "/away/rooms").
// Ranges of references are the caller's (the house's comfort range).
FieldProblems ValidateReferenceSchedule(const ReferenceSchedule& schedule, int room_count);

// "mon" ... "sun" <-> weekday index 0..6; -1 for anything else.
int WeekdayFromName(const std::string& name);
const char* WeekdayName(int weekday);

}  // namespace heatmpc
