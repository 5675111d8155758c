#pragma once
// The excitation day (thesis section 2.2, Figure 2.4 and Table 2.1; docs/identification.md):
// for 24 hours the valves follow staggered openings instead of the comfort MPC's choice, so
// rooms are heated at different times and the inner walls between them become identifiable.
//
// The thesis opened one room every four hours in a randomised order until all were open,
// then closed them one by one in the same way, over 30 days. A day is shorter, and a real
// heat pump cannot run for one open circuit (below its minimum output the compressor stops
// at low load and locks out for hours: a staircase from one open room up to all of them and
// back stalled on the plant twin). So the staircase is turned into a rotation: each room's
// valve is a square wave of period 24 h / `cycles`, open for the first half of it, and room k
// of a randomised order lags room k-1 by 1/n of a period. Rooms thus open (and close) one
// after another in that order, no two in the same slot while a period has a slot per room,
// about half of them are open at any time (a steady load the heat pump can take, never
// none), and the rotation is already running at the day's first slot.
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
  // Periods of each room's square wave per day: 4 gives 3 h open, 3 h closed (the thesis
  // switched a room every 4 h), each room opened four times.
  int cycles = 4;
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
  int cycles() const { return cycles_; }
  int period_slots() const { return slots() / cycles_; }
  // Whether the slot containing time_s lies inside the day.
  bool Active(int64_t time_s) const;
  // The slot of time_s counted from the start (0 .. slots() - 1 while active; negative
  // before, slots() or more after).
  int SlotIndex(int64_t time_s) const;
  // The order rooms open in (and close in): room indices, house order.
  const std::vector<int>& OpeningOrder() const { return order_; }
  // Which valves the schedule has open in the slot of time_s; all closed outside the day.
  std::vector<bool> ValvesOpen(int64_t time_s) const;
  // The slot (counted from the start) at which room `room` opens in period `cycle` (or, with
  // open false, closes: the first slot it is closed after that opening).
  int SwitchSlot(int cycle, int room, bool open) const;

 private:
  int rooms_;
  int64_t start_s_;
  int64_t slot_s_;
  int cycles_;
  std::vector<int> order_;
  std::vector<int> rank_;  // rank_[room] = position in order_
};

// The comfort guard, per room: a room at or below reference - band_cold + margin_cold gets
// heat whatever the schedule says (forced_open), one at or above reference + band_warm -
// margin_warm is closed (forced_closed); between the two the schedule's valve stands.
struct ExcitationGuardResult {
  std::vector<bool> valves_open;
  std::vector<int> forced_open;    // room indices
  std::vector<int> forced_closed;  // room indices
};
// margin_share: how near a bound counts as near it, as a share of that side of the band
// (clamped to [0, 1]).
ExcitationGuardResult ExcitationComfortGuard(const std::vector<bool>& scheduled,
                                             const std::vector<double>& temperature_k,
                                             const std::vector<double>& references_k,
                                             double band_cold_k, double band_warm_k,
                                             double margin_share);

}  // namespace heatmpc
