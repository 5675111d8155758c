#include "core/signals/reference_schedule.h"

#include <algorithm>
#include <cmath>

#include "core/common/time.h"

namespace heatmpc {
namespace {

constexpr int64_t kMinutesPerDay = 1440;

// 01:00 UTC on the last Sunday of month (1..12) of year, s since the epoch.
int64_t LastSundayOneUtc(int year, int month) {
  const int64_t next =
      month == 12 ? DaysFromCivil(year + 1, 1, 1) : DaysFromCivil(year, month + 1, 1);
  int64_t day = next - 1;
  // 1970-01-01 was a Thursday, so Sunday is the day with (days + 4) mod 7 == 0.
  while (((day + 4) % 7 + 7) % 7 != 0) --day;
  return day * kSecondsPerDay + 3600;
}

// ISO weekday of a day count since the epoch: 0 = Monday (1970-01-01 was a Thursday, 3).
int WeekdayOfDay(int64_t day) { return static_cast<int>(((day + 3) % 7 + 7) % 7); }

}  // namespace

bool AwayOverride::Covers(int room) const {
  return rooms.empty() || std::find(rooms.begin(), rooms.end(), room) != rooms.end();
}

bool ReferenceSchedule::empty() const {
  if (away) return false;
  return std::all_of(rooms.begin(), rooms.end(), [](const auto& r) { return r.empty(); });
}

int64_t CopenhagenUtcOffsetS(int64_t utc_s) {
  const int year = UtcFromUnixSeconds(utc_s).year;
  const bool summer = utc_s >= LastSundayOneUtc(year, 3) && utc_s < LastSundayOneUtc(year, 10);
  return summer ? 7200 : 3600;
}

int64_t ShiftCopenhagenDays(int64_t utc_s, int64_t days) {
  const int64_t local_s = utc_s + CopenhagenUtcOffsetS(utc_s) + days * kSecondsPerDay;
  const int64_t summer = local_s - 7200;
  return CopenhagenUtcOffsetS(summer) == 7200 ? summer : local_s - 3600;
}

std::optional<ScheduledReference> ScheduledReferenceAt(const std::vector<ScheduleSwitch>& points,
                                                       int64_t time_s) {
  if (points.empty()) return std::nullopt;
  const int64_t local_s = time_s + CopenhagenUtcOffsetS(time_s);
  const int64_t today = FloorToMultiple(local_s, kSecondsPerDay) / kSecondsPerDay;
  const int64_t minute_now = (local_s - today * kSecondsPerDay) / 60;
  // Today at or before now, then each earlier day: the first day with a switch point holds
  // the one in force. Eight days so that a point on this weekday later today is found a
  // week back.
  for (int64_t back = 0; back <= 7; ++back) {
    const int64_t day = today - back;
    const int weekday = WeekdayOfDay(day);
    const ScheduleSwitch* best = nullptr;
    for (const ScheduleSwitch& p : points) {
      if ((p.weekdays & (1 << weekday)) == 0) continue;
      if (back == 0 && p.minute_of_day > minute_now) continue;
      if (best == nullptr || p.minute_of_day > best->minute_of_day) best = &p;
    }
    if (best == nullptr) continue;
    const int64_t since_local_s = day * kSecondsPerDay + best->minute_of_day * 60;
    // The offset an hour before the local instant is the one before any change that
    // night, so a switch in the skipped spring hour lands just after the change.
    int64_t since_s = since_local_s - CopenhagenUtcOffsetS(since_local_s - 3600);
    if (since_s > time_s) since_s = time_s;
    return ScheduledReference{since_s, best->reference_k};
  }
  return std::nullopt;  // no point has a weekday bit (ValidateReferenceSchedule refuses it)
}

std::vector<double> ReferencesInForce(const ReferenceSchedule& schedule,
                                      const std::vector<ManualReference>& manual, int64_t time_s) {
  std::vector<double> out(manual.size());
  for (size_t i = 0; i < manual.size(); ++i) {
    const int room = static_cast<int>(i);
    if (schedule.away && time_s < schedule.away->until_s && schedule.away->Covers(room)) {
      out[i] = schedule.away->reference_k;
      continue;
    }
    const std::optional<ScheduledReference> scheduled =
        i < schedule.rooms.size() ? ScheduledReferenceAt(schedule.rooms[i], time_s) : std::nullopt;
    // A manual value set at or after the switch in force is newer than it and holds.
    out[i] = scheduled && manual[i].set_s < scheduled->since_s ? scheduled->reference_k
                                                               : manual[i].reference_k;
  }
  return out;
}

std::vector<std::vector<double>> ReferenceTrajectory(const ReferenceSchedule& schedule,
                                                     const std::vector<ManualReference>& manual,
                                                     int64_t start_s, int64_t period_s, int count) {
  std::vector<std::vector<double>> out;
  out.reserve(std::max(count, 0));
  for (int j = 0; j < count; ++j) {
    out.push_back(ReferencesInForce(schedule, manual, start_s + j * period_s));
  }
  return out;
}

FieldProblems ValidateReferenceSchedule(const ReferenceSchedule& schedule, int room_count) {
  FieldProblems problems;
  if (static_cast<int>(schedule.rooms.size()) > room_count) {
    problems.push_back(
        {"/rooms", "has more rooms than the house (" + std::to_string(room_count) + ")"});
  }
  for (size_t i = 0; i < schedule.rooms.size(); ++i) {
    const std::vector<ScheduleSwitch>& points = schedule.rooms[i];
    for (size_t j = 0; j < points.size(); ++j) {
      const ScheduleSwitch& p = points[j];
      const std::string entry = "/rooms/" + std::to_string(i) + "/" + std::to_string(j);
      if (p.weekdays <= 0 || p.weekdays > kEveryWeekday) {
        problems.push_back({entry + "/weekdays", "must name at least one day"});
      }
      if (p.minute_of_day < 0 || p.minute_of_day >= kMinutesPerDay) {
        problems.push_back({entry + "/minute_of_day", "must be a time of day 00:00..23:59"});
      }
      if (!std::isfinite(p.reference_k))
        problems.push_back({entry + "/reference_k", "must be finite"});
      for (size_t k = 0; k < j; ++k) {
        if ((points[k].weekdays & p.weekdays) != 0 && points[k].minute_of_day == p.minute_of_day) {
          problems.push_back(
              {entry, "entry " + std::to_string(k) + " switches at this day and time already"});
          break;
        }
      }
    }
  }
  if (schedule.away) {
    if (!std::isfinite(schedule.away->reference_k))
      problems.push_back({"/away/reference_k", "must be finite"});
    for (int room : schedule.away->rooms) {
      if (room < 0 || room >= room_count) {
        problems.push_back({"/away/rooms", "room index " + std::to_string(room) + " out of range"});
        break;
      }
    }
  }
  return problems;
}

int WeekdayFromName(const std::string& name) {
  static const char* const kNames[] = {"mon", "tue", "wed", "thu", "fri", "sat", "sun"};
  for (int d = 0; d < 7; ++d) {
    if (name == kNames[d]) return d;
  }
  return -1;
}

const char* WeekdayName(int weekday) {
  static const char* const kNames[] = {"mon", "tue", "wed", "thu", "fri", "sat", "sun"};
  return weekday >= 0 && weekday < 7 ? kNames[weekday] : "";
}

}  // namespace heatmpc
