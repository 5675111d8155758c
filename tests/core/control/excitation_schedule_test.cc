#include "core/control/excitation_schedule.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace heatmpc {
namespace {

constexpr int64_t kStart = 1609459200;  // 2021-01-01T00:00:00Z
constexpr int64_t kSlot = 900;

// Openings of each room over the day (a closed -> open transition, or open in slot 0).
std::vector<int> Openings(const ExcitationSchedule& s, int rooms, std::vector<int>* first_slot) {
  std::vector<int> count(rooms, 0);
  first_slot->assign(rooms, -1);
  std::vector<bool> before(rooms, false);
  for (int j = 0; j < s.slots(); ++j) {
    const std::vector<bool> now = s.ValvesOpen(kStart + j * kSlot);
    for (int r = 0; r < rooms; ++r) {
      if (now[r] && !before[r]) {
        ++count[r];
        if ((*first_slot)[r] < 0) (*first_slot)[r] = j;
      }
    }
    before = now;
  }
  return count;
}

TEST(ExcitationSchedule, EveryRoomOpensOncePerCycleAtItsOwnTime) {
  const int rooms = 11;  // the default house
  const ExcitationSchedule s("bk2020", rooms, kStart, kSlot);
  ASSERT_EQ(s.slots(), 96);
  ASSERT_EQ(s.cycles(), 2);
  std::vector<int> first;
  const std::vector<int> count = Openings(s, rooms, &first);
  for (int r = 0; r < rooms; ++r) EXPECT_EQ(count[r], 2) << "room " << r;
  // Staggered: no two rooms open in the same slot.
  EXPECT_EQ(std::set<int>(first.begin(), first.end()).size(), static_cast<size_t>(rooms));
  // Every room is open for about half a cycle (12/22 of 48 slots, within rounding).
  for (int c = 0; c < s.cycles(); ++c) {
    for (int r = 0; r < rooms; ++r) {
      const int open_slots = s.SwitchSlot(c, r, false) - s.SwitchSlot(c, r, true);
      EXPECT_GE(open_slots, 25);
      EXPECT_LE(open_slots, 27);
    }
  }
  // Some valve is open in every slot of the day, so the heat pump never has to stop.
  for (int j = 0; j < s.slots(); ++j) {
    const std::vector<bool> v = s.ValvesOpen(kStart + j * kSlot);
    EXPECT_TRUE(std::find(v.begin(), v.end(), true) != v.end()) << "slot " << j;
  }
}

TEST(ExcitationSchedule, OrderIsRandomisedPerCycleAndFixedPerHouseAndStart) {
  const ExcitationSchedule a("bk2020", 11, kStart, kSlot);
  const ExcitationSchedule again("bk2020", 11, kStart + 300, kSlot);  // same slot
  const ExcitationSchedule other("cottage", 11, kStart, kSlot);
  EXPECT_EQ(a.OpeningOrder(0), again.OpeningOrder(0));
  EXPECT_EQ(a.OpeningOrder(1), again.OpeningOrder(1));
  EXPECT_NE(a.OpeningOrder(0), other.OpeningOrder(0));
  EXPECT_NE(a.OpeningOrder(0), a.OpeningOrder(1));
  std::vector<int> identity(11);
  for (int i = 0; i < 11; ++i) identity[i] = i;
  EXPECT_NE(a.OpeningOrder(0), identity);
  // Each order is a permutation of the rooms.
  std::vector<int> sorted = a.OpeningOrder(1);
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, identity);
}

TEST(ExcitationSchedule, RoomsOpenInTheDrawnOrderAndNothingOutsideTheDay) {
  const ExcitationSchedule s("bk2020", 4, kStart, kSlot);
  const std::vector<int>& order = s.OpeningOrder(0);
  for (int k = 1; k < 4; ++k) {
    EXPECT_LT(s.SwitchSlot(0, order[k - 1], true), s.SwitchSlot(0, order[k], true));
  }
  EXPECT_TRUE(s.ValvesOpen(kStart)[order[0]]);
  EXPECT_FALSE(s.Active(kStart - 1));
  EXPECT_TRUE(s.Active(kStart));
  EXPECT_TRUE(s.Active(kStart + 86400 - 1));
  EXPECT_FALSE(s.Active(kStart + 86400));
  for (bool v : s.ValvesOpen(kStart - kSlot)) EXPECT_FALSE(v);
  for (bool v : s.ValvesOpen(kStart + 86400)) EXPECT_FALSE(v);
}

TEST(ExcitationSchedule, ManyRoomsStillOpenEveryRoom) {
  // More rooms than a half-cycle has slots: switches share slots, none is lost.
  const int rooms = 40;
  const ExcitationSchedule s("big", rooms, kStart, kSlot);
  std::vector<int> first;
  const std::vector<int> count = Openings(s, rooms, &first);
  for (int r = 0; r < rooms; ++r) EXPECT_GE(count[r], 2) << "room " << r;
}

TEST(ExcitationComfortGuard, ColdRoomGetsHeatAndWarmRoomIsClosed) {
  const double ref = 294.15, band = 1.0, margin = 0.3;
  // Room 0 cold and scheduled closed; room 1 warm and scheduled open; rooms 2, 3 inside
  // the band follow the schedule.
  const ExcitationGuardResult g = ExcitationComfortGuard(
      {false, true, true, false}, {ref - 0.8, ref + 0.8, ref + 0.5, ref - 0.5},
      {ref, ref, ref, ref}, band, margin);
  EXPECT_EQ(g.valves_open, (std::vector<bool>{true, false, true, false}));
  EXPECT_EQ(g.forced_open, std::vector<int>{0});
  EXPECT_EQ(g.forced_closed, std::vector<int>{1});
}

}  // namespace
}  // namespace heatmpc
