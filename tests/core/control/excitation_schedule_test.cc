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

TEST(ExcitationSchedule, EveryRoomOpensFourTimesAtItsOwnTimeWithASteadyLoad) {
  const int rooms = 11;  // the default house
  const ExcitationSchedule s("bk2020", rooms, kStart, kSlot);
  ASSERT_EQ(s.slots(), 96);
  ASSERT_EQ(s.cycles(), 4);
  std::vector<int> first;
  const std::vector<int> count = Openings(s, rooms, &first);
  std::vector<int> open_slots(rooms, 0);
  for (int j = 0; j < s.slots(); ++j) {
    const std::vector<bool> v = s.ValvesOpen(kStart + j * kSlot);
    const int open = static_cast<int>(std::count(v.begin(), v.end(), true));
    // About half the rooms open in every slot: the heat pump is never without a circuit,
    // nor asked for all at once.
    EXPECT_GE(open, rooms / 2 - 1) << "slot " << j;
    EXPECT_LE(open, rooms / 2 + 2) << "slot " << j;
    for (int r = 0; r < rooms; ++r) open_slots[r] += v[r];
  }
  for (int r = 0; r < rooms; ++r) {
    EXPECT_GE(count[r], 4) << "room " << r;
    EXPECT_EQ(open_slots[r], 48) << "room " << r << " open half the day";
  }
  // Staggered: within a period no two rooms open in the same slot.
  std::set<int> opening_slots;
  for (int r = 0; r < rooms; ++r) opening_slots.insert(s.SwitchSlot(0, r, true));
  EXPECT_EQ(opening_slots.size(), static_cast<size_t>(rooms));
}

TEST(ExcitationSchedule, OrderIsRandomisedAndFixedPerHouseAndStart) {
  const ExcitationSchedule a("bk2020", 11, kStart, kSlot);
  const ExcitationSchedule again("bk2020", 11, kStart + 300, kSlot);  // same slot
  const ExcitationSchedule other("cottage", 11, kStart, kSlot);
  const ExcitationSchedule later("bk2020", 11, kStart + 86400, kSlot);
  EXPECT_EQ(a.OpeningOrder(), again.OpeningOrder());
  for (int j = 0; j < a.slots(); ++j) {
    EXPECT_EQ(a.ValvesOpen(kStart + j * kSlot), again.ValvesOpen(kStart + j * kSlot));
  }
  EXPECT_NE(a.OpeningOrder(), other.OpeningOrder());
  EXPECT_NE(a.OpeningOrder(), later.OpeningOrder());
  std::vector<int> identity(11);
  for (int i = 0; i < 11; ++i) identity[i] = i;
  EXPECT_NE(a.OpeningOrder(), identity);
  // The order is a permutation of the rooms.
  std::vector<int> sorted = a.OpeningOrder();
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, identity);
}

TEST(ExcitationSchedule, RoomsOpenInTheDrawnOrderAndNothingOutsideTheDay) {
  const ExcitationSchedule s("bk2020", 4, kStart, kSlot);
  const std::vector<int>& order = s.OpeningOrder();
  for (int k = 1; k < 4; ++k) {
    EXPECT_LT(s.SwitchSlot(0, order[k - 1], true), s.SwitchSlot(0, order[k], true));
  }
  // The first room of the order opens at the day's first slot.
  EXPECT_TRUE(s.ValvesOpen(kStart)[order[0]]);
  EXPECT_FALSE(s.Active(kStart - 1));
  EXPECT_TRUE(s.Active(kStart));
  EXPECT_TRUE(s.Active(kStart + 86400 - 1));
  EXPECT_FALSE(s.Active(kStart + 86400));
  for (bool v : s.ValvesOpen(kStart - kSlot)) EXPECT_FALSE(v);
  for (bool v : s.ValvesOpen(kStart + 86400)) EXPECT_FALSE(v);
}

TEST(ExcitationSchedule, ManyRoomsStillOpenEveryRoom) {
  // More rooms than a period has slots: switches share slots, none is lost.
  const int rooms = 40;
  const ExcitationSchedule s("big", rooms, kStart, kSlot);
  std::vector<int> first;
  const std::vector<int> count = Openings(s, rooms, &first);
  for (int r = 0; r < rooms; ++r) EXPECT_GE(count[r], 4) << "room " << r;
}

TEST(ExcitationComfortGuard, ColdRoomGetsHeatAndWarmRoomIsClosed) {
  // The band is asymmetric (0.5 K cold, 1.5 K warm) and the guard acts 30 % of each side
  // before its bound: heat at or below -0.35 K, close at or above +1.05 K.
  const double ref = 294.15, band_cold = 0.5, band_warm = 1.5, share = 0.3;
  // Room 0 cold and scheduled closed; room 1 warm and scheduled open; rooms 2 (+0.9 K:
  // inside the warm side, which a symmetric 0.5 K band would have closed) and 3 inside
  // the band follow the schedule.
  const ExcitationGuardResult g = ExcitationComfortGuard(
      {false, true, true, false}, {ref - 0.4, ref + 1.1, ref + 0.9, ref - 0.3},
      {ref, ref, ref, ref}, band_cold, band_warm, share);
  EXPECT_EQ(g.valves_open, (std::vector<bool>{true, false, true, false}));
  EXPECT_EQ(g.forced_open, std::vector<int>{0});
  EXPECT_EQ(g.forced_closed, std::vector<int>{1});
}

}  // namespace
}  // namespace heatmpc
