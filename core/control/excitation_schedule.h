#pragma once
// The excitation day (thesis section 2.2, Figure 2.4 and Table 2.1; docs/identification.md):
// for 24 hours the valves follow staggered openings instead of the comfort MPC's choice, so
// rooms are heated at different times and the inner walls between them become identifiable.
//
// The thesis opened one room every four hours in a randomised order until all were open,
// then closed them one by one in the same way, over 30 days. A day is shorter, so the day
// here holds `cycles` such staircases: in each cycle the rooms open one after another in a
// randomised order, evenly spaced over its first half, and close in the same order over its
// second half, the last as the next cycle's first opens: every room is open for about half
// a cycle, some valve is open all day (the heat pump never has to stop and wait out its
// minimum off-time), and no two rooms switch together while a half-cycle has a slot per
// room. Each cycle draws its own order, so the pairs of rooms heated together change.
//
// The schedule is a pure function of the house id, the number of rooms, the requested
// start and the time: a server restarted mid-day carries on where it was. The order is
// drawn from a fixed generator (std::mt19937_64, whose output the standard fixes) with a
// Fisher-Yates shuffle written out here, so it is the same on every platform.
//
// The comfort guard (ExcitationComfortGuard) keeps the day inside the comfort band: the
// schedule decides only where the band leaves room to.
//
// Thread-safety: immutable after construction.

#include <cstdint>
#include <string>
#include <vector>

namespace heatmpc {

inline constexpr int64_t kExcitationDayS = 86400;

struct ExcitationScheduleOptions {
  int cycles = 2;  // staircases (open all, close all) per day
};

class ExcitationSchedule {
 public:
  // start_s is floored to its slot: the day runs from that slot for 86400 s. slot_s > 0,
  // rooms >= 0 (a house without rooms has nothing to open).
  ExcitationSchedule(const std::string& house_id, int rooms, int64_t start_s, int64_t slot_s,
                     ExcitationScheduleOptions options = {});

  int64_t start_s() const { return start_s_; }
  int64_t end_s() const { return start_s_ + kExcitationDayS; }
  int64_t slot_s() const { return slot_s_; }
  int slots() const { return static_cast<int>(kExcitationDayS / slot_s_); }
  int cycles() const { return static_cast<int>(orders_.size()); }
  // Whether the slot containing time_s lies inside the day.
  bool Active(int64_t time_s) const;
  // The slot of time_s counted from the start (0 .. slots() - 1 while active; negative
  // before, slots() or more after).
  int SlotIndex(int64_t time_s) const;
  // The order rooms open in (and close in) during cycle c: room indices, house order.
  const std::vector<int>& OpeningOrder(int cycle) const { return orders_[cycle]; }
  // Which valves the schedule has open in the slot of time_s; all closed outside the day.
  std::vector<bool> ValvesOpen(int64_t time_s) const;
  // The slot (counted from the start) at which room `room` opens (or, with open false,
  // closes: the first slot it is closed) in cycle c.
  int SwitchSlot(int cycle, int room, bool open) const;

 private:
  int rooms_;
  int64_t start_s_;
  int64_t slot_s_;
  std::vector<std::vector<int>> orders_;  // per cycle
  std::vector<std::vector<int>> rank_;    // per cycle: rank_[c][room] = position in order
};

// The comfort guard, per room: a room at or below reference - band + margin gets heat
// whatever the schedule says (forced_open), one at or above reference + band - margin is
// closed (forced_closed); between the two the schedule's valve stands.
struct ExcitationGuardResult {
  std::vector<bool> valves_open;
  std::vector<int> forced_open;    // room indices
  std::vector<int> forced_closed;  // room indices
};
// margin_k: how near a bound counts as near it (clamped to [0, band_k]).
ExcitationGuardResult ExcitationComfortGuard(const std::vector<bool>& scheduled,
                                             const std::vector<double>& temperature_k,
                                             const std::vector<double>& references_k, double band_k,
                                             double margin_k);

}  // namespace heatmpc
