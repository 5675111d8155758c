#include "core/signals/reference_schedule.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc {
namespace {

constexpr int kWeekdays = 0x1f;  // Monday..Friday
constexpr int kWeekend = 0x60;
// Monday 2021-01-04 00:00 UTC (01:00 in Copenhagen, CET).
const int64_t kMonday = UnixSecondsFromUtc({2021, 1, 4, 0, 0, 0});

double K(double c) { return KelvinFromCelsius(c); }

// The night setback of docs/schedules.md: weekdays 21 C 06-08 and 16-22, weekends 06-22,
// 18 C otherwise.
std::vector<ScheduleSwitch> Setback() {
  return {{kWeekdays, 6 * 60, K(21)},
          {kWeekdays, 8 * 60, K(18)},
          {kWeekdays, 16 * 60, K(21)},
          {kEveryWeekday, 22 * 60, K(18)},
          {kWeekend, 6 * 60, K(21)}};
}

TEST(CopenhagenTime, IsCetInWinterAndCestFromLastSundayOfMarchToLastSundayOfOctober) {
  EXPECT_EQ(CopenhagenUtcOffsetS(kMonday), 3600);
  // 2021: summer time from 28 March 01:00 UTC to 31 October 01:00 UTC.
  EXPECT_EQ(CopenhagenUtcOffsetS(UnixSecondsFromUtc({2021, 3, 28, 0, 59, 59})), 3600);
  EXPECT_EQ(CopenhagenUtcOffsetS(UnixSecondsFromUtc({2021, 3, 28, 1, 0, 0})), 7200);
  EXPECT_EQ(CopenhagenUtcOffsetS(UnixSecondsFromUtc({2021, 10, 31, 0, 59, 59})), 7200);
  EXPECT_EQ(CopenhagenUtcOffsetS(UnixSecondsFromUtc({2021, 10, 31, 1, 0, 0})), 3600);
}

TEST(ReferenceSchedule, SwitchesAtLocalTimesOnTheirWeekdays) {
  const std::vector<ScheduleSwitch> s = Setback();
  // Monday 05:59 local (04:59 UTC): still Sunday 22:00's 18 C.
  std::optional<ScheduledReference> r = ScheduledReferenceAt(s, kMonday + 4 * 3600 + 59 * 60);
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->reference_k, K(18));
  EXPECT_EQ(r->since_s, kMonday - 3 * 3600);  // Sunday 22:00 local = 21:00 UTC
  // Monday 06:00 local = 05:00 UTC.
  r = ScheduledReferenceAt(s, kMonday + 5 * 3600);
  EXPECT_DOUBLE_EQ(r->reference_k, K(21));
  EXPECT_EQ(r->since_s, kMonday + 5 * 3600);
  EXPECT_DOUBLE_EQ(ScheduledReferenceAt(s, kMonday + 10 * 3600)->reference_k, K(18));  // 11:00
  EXPECT_DOUBLE_EQ(ScheduledReferenceAt(s, kMonday + 16 * 3600)->reference_k, K(21));  // 17:00
  // Saturday 09:00 local: the weekend keeps 21 C all day.
  EXPECT_DOUBLE_EQ(ScheduledReferenceAt(s, kMonday + 5 * kSecondsPerDay + 8 * 3600)->reference_k,
                   K(21));
}

TEST(ReferenceSchedule, OnePointAWeekHoldsAllWeek) {
  const std::vector<ScheduleSwitch> s = {{1 << 2, 12 * 60, K(19)}};  // Wednesday 12:00
  // Wednesday 11:00 local: the point of the Wednesday before.
  const std::optional<ScheduledReference> r =
      ScheduledReferenceAt(s, kMonday + 2 * kSecondsPerDay + 10 * 3600);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->since_s, kMonday - 5 * kSecondsPerDay + 11 * 3600);
}

TEST(ReferenceSchedule, SwitchesAtLocalTimeInSummer) {
  // Monday 2021-06-07 06:00 CEST = 04:00 UTC.
  const int64_t monday = UnixSecondsFromUtc({2021, 6, 7, 0, 0, 0});
  EXPECT_DOUBLE_EQ(ScheduledReferenceAt(Setback(), monday + 3 * 3600 + 59 * 60)->reference_k,
                   K(18));
  EXPECT_DOUBLE_EQ(ScheduledReferenceAt(Setback(), monday + 4 * 3600)->reference_k, K(21));
}

TEST(ReferencesInForce, ManualHoldsUntilTheNextSwitchAndAwayBeatsBoth) {
  ReferenceSchedule schedule;
  schedule.rooms = {Setback(), {}};
  // Monday 18:00 local (17:00 UTC) someone sets 23 C in both rooms.
  const int64_t set_s = kMonday + 17 * 3600;
  const std::vector<ManualReference> manual = {{K(23), set_s}, {K(23), set_s}};
  // Set at 15:00 local, before the 16:00 switch: by 18:00 the schedule has taken over.
  const std::vector<ManualReference> earlier = {{K(23), kMonday + 14 * 3600},
                                                {K(23), kMonday + 14 * 3600}};
  EXPECT_EQ(ReferencesInForce(schedule, earlier, set_s), (std::vector<double>{K(21), K(23)}));
  EXPECT_EQ(ReferencesInForce(schedule, manual, set_s + 3600), (std::vector<double>{K(23), K(23)}));
  // 22:00 local: the night setback takes room 0 back; room 1 has no schedule and keeps 23.
  EXPECT_EQ(ReferencesInForce(schedule, manual, kMonday + 21 * 3600),
            (std::vector<double>{K(18), K(23)}));
  schedule.away = AwayOverride{kMonday + 2 * kSecondsPerDay, K(16), {1}};
  EXPECT_EQ(ReferencesInForce(schedule, manual, set_s + 3600), (std::vector<double>{K(23), K(16)}));
  EXPECT_EQ(ReferencesInForce(schedule, manual, kMonday + 2 * kSecondsPerDay),
            (std::vector<double>{K(18), K(23)}));  // the away override ended
  schedule.away->rooms.clear();                    // every room
  EXPECT_EQ(ReferencesInForce(schedule, manual, set_s), (std::vector<double>{K(16), K(16)}));
}

TEST(ReferenceTrajectory, SamplesTheReferencesInForceAtEachPeriodStart) {
  ReferenceSchedule schedule;
  schedule.rooms = {Setback()};
  const std::vector<ManualReference> manual = {{K(20), 0}};
  // From Monday 04:00 local, hourly: 18 18 21 21 18.
  const auto t = ReferenceTrajectory(schedule, manual, kMonday + 3 * 3600, 3600, 5);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[0][0], K(18));
  EXPECT_EQ(t[1][0], K(18));
  EXPECT_EQ(t[2][0], K(21));
  EXPECT_EQ(t[3][0], K(21));
  EXPECT_EQ(t[4][0], K(18));
  // Without a schedule every entry is the manual reference.
  const auto flat = ReferenceTrajectory(ReferenceSchedule{}, manual, kMonday, 900, 3);
  EXPECT_EQ(flat, (std::vector<std::vector<double>>(3, {K(20)})));
  EXPECT_TRUE(ReferenceSchedule{}.empty());
  EXPECT_FALSE(schedule.empty());
}

TEST(ValidateReferenceSchedule, NamesTheBadEntry) {
  ReferenceSchedule s;
  s.rooms = {{{kWeekdays, 6 * 60, K(21)}, {1, 6 * 60, K(19)}}};
  FieldProblems problems = ValidateReferenceSchedule(s, 1);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "/rooms/0/1");
  s.rooms = {{{0, 6 * 60, K(21)}}};
  problems = ValidateReferenceSchedule(s, 1);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "/rooms/0/0/weekdays");
  s.rooms = {{{1, 1440, K(21)}, {0, 0, NAN}}};
  problems = ValidateReferenceSchedule(s, 1);
  ASSERT_EQ(problems.size(), 3u);  // every problem, not only the first
  EXPECT_EQ(problems[0].path, "/rooms/0/0/minute_of_day");
  EXPECT_EQ(problems[1].path, "/rooms/0/1/weekdays");
  EXPECT_EQ(problems[2].path, "/rooms/0/1/reference_k");
  s.rooms = {{{1, 0, K(21)}}};
  EXPECT_TRUE(ValidateReferenceSchedule(s, 1).empty());
  ASSERT_FALSE(ValidateReferenceSchedule(s, 0).empty());
  EXPECT_EQ(ValidateReferenceSchedule(s, 0)[0].path, "/rooms");
  EXPECT_EQ(WeekdayFromName("sun"), 6);
  EXPECT_EQ(WeekdayFromName("Sunday"), -1);
}

}  // namespace
}  // namespace heatmpc
