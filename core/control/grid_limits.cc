#include "core/control/grid_limits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/model/heat_pump_model.h"
#include "core/signals/reference_schedule.h"

namespace heatmpc {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int64_t kLongestLockS = 86400;
constexpr int64_t kLongestCapS = 31 * 86400;
// Below this lift the Carnot COP grows without bound; the flex MPC holds it there too.
constexpr double kMinimumLiftK = 5.0;

// Days since the epoch of the Danish local day containing time_s.
int64_t LocalDay(int64_t time_s) {
  return FloorToMultiple(time_s + CopenhagenUtcOffsetS(time_s), kSecondsPerDay) / kSecondsPerDay;
}

// ISO weekday of a day count since the epoch: 0 = Monday (1970-01-01 was a Thursday).
int Weekday(int64_t day) { return static_cast<int>(((day + 3) % 7 + 7) % 7); }

// The UTC instant of a Danish local time given as seconds since the epoch read as if UTC.
int64_t UtcFromLocal(int64_t local_s) {
  const int64_t summer = local_s - 7200, winter = local_s - 3600;
  if (CopenhagenUtcOffsetS(summer) == 7200) return summer;  // also the first of a repeated hour
  if (CopenhagenUtcOffsetS(winter) == 3600) return winter;
  // The hour skipped in spring: the change happens at a whole UTC hour after `summer`.
  return FloorToMultiple(summer, 3600) + 3600;
}

bool Overlaps(const GridLimitInterval& g, int64_t from_s, int64_t to_s) {
  return g.from_s < to_s && g.to_s > from_s;
}

}  // namespace

std::vector<GridLimitInterval> ExpandGridLimitWindows(const GridLimitsConfig& config,
                                                      int64_t from_s, int64_t to_s) {
  std::vector<GridLimitInterval> out;
  if (config.windows.empty() || to_s <= from_s) return out;
  // A window starts on its local day and lasts at most a day, so the days from the one
  // before from_s's up to to_s's cover every window that overlaps.
  for (int64_t day = LocalDay(from_s) - 1; day <= LocalDay(to_s); ++day) {
    const int weekday = Weekday(day);
    for (const GridLimitWindowConfig& w : config.windows) {
      if (!w.weekdays.empty() &&
          std::find(w.weekdays.begin(), w.weekdays.end(), weekday) == w.weekdays.end()) {
        continue;
      }
      const int64_t start_local = day * kSecondsPerDay + int64_t{w.start_minute} * 60;
      int64_t end_local = day * kSecondsPerDay + int64_t{w.end_minute} * 60;
      if (end_local <= start_local) end_local += kSecondsPerDay;
      GridLimitInterval g{UtcFromLocal(start_local), UtcFromLocal(end_local), w.lock,
                          w.lock ? 0.0 : w.electric_power_max_w};
      if (g.to_s > g.from_s && Overlaps(g, from_s, to_s)) out.push_back(g);
    }
  }
  std::stable_sort(
      out.begin(), out.end(),
      [](const GridLimitInterval& a, const GridLimitInterval& b) { return a.from_s < b.from_s; });
  return out;
}

std::vector<GridLimitInterval> MergeGridLimits(const GridLimitsConfig& config,
                                               const std::vector<GridLimitInterval>& pushed,
                                               int64_t from_s, int64_t to_s) {
  std::vector<GridLimitInterval> out = ExpandGridLimitWindows(config, from_s, to_s);
  for (const GridLimitInterval& g : pushed) {
    if (Overlaps(g, from_s, to_s)) out.push_back(g);
  }
  std::stable_sort(
      out.begin(), out.end(),
      [](const GridLimitInterval& a, const GridLimitInterval& b) { return a.from_s < b.from_s; });
  return out;
}

bool GridLimitSteps::any() const {
  return std::find(locked.begin(), locked.end(), true) != locked.end() ||
         std::any_of(electric_power_max_w.begin(), electric_power_max_w.end(),
                     [](double cap) { return cap < kInfinity; });
}

GridLimitSteps GridLimitsForSteps(const std::vector<GridLimitInterval>& limits, int64_t start_s,
                                  int64_t step_s, int steps) {
  GridLimitSteps out;
  out.locked.assign(std::max(steps, 0), false);
  out.electric_power_max_w.assign(std::max(steps, 0), kInfinity);
  for (int j = 0; j < steps; ++j) {
    const int64_t from = start_s + j * step_s, to = from + step_s;
    for (const GridLimitInterval& g : limits) {
      if (!Overlaps(g, from, to)) continue;
      if (g.lock) {
        out.locked[j] = true;
      } else {
        out.electric_power_max_w[j] = std::min(out.electric_power_max_w[j], g.electric_power_max_w);
      }
    }
  }
  return out;
}

std::optional<int64_t> LockOverlapping(const std::vector<GridLimitInterval>& limits, int64_t from_s,
                                       int64_t to_s) {
  std::optional<int64_t> until;
  for (const GridLimitInterval& g : limits) {
    if (g.lock && Overlaps(g, from_s, to_s)) until = std::max(until.value_or(g.to_s), g.to_s);
  }
  if (!until) return until;
  // Follow locks that overlap or touch the end found so far.
  for (bool extended = true; extended;) {
    extended = false;
    for (const GridLimitInterval& g : limits) {
      if (g.lock && g.from_s <= *until && g.to_s > *until) {
        until = g.to_s;
        extended = true;
      }
    }
  }
  return until;
}

ElectricCap ElectricCapOverlapping(const std::vector<GridLimitInterval>& limits, int64_t from_s,
                                   int64_t to_s) {
  ElectricCap cap{kInfinity, to_s};
  for (const GridLimitInterval& g : limits) {
    if (g.lock || !Overlaps(g, from_s, to_s)) continue;
    if (g.electric_power_max_w < cap.electric_power_max_w) cap = {g.electric_power_max_w, g.to_s};
  }
  return cap;
}

FieldProblems ValidateGridLimitIntervals(const std::vector<GridLimitInterval>& pushed,
                                         const GridLimitsConfig& config,
                                         const std::string& prefix) {
  FieldProblems problems;
  std::vector<size_t> locks;  // valid pushed locks, by index
  for (size_t i = 0; i < pushed.size(); ++i) {
    const GridLimitInterval& g = pushed[i];
    const std::string p = prefix + "/" + std::to_string(i);
    if (g.to_s <= g.from_s) {
      problems.push_back({p + "/to_s", "must be after from_s"});
      continue;
    }
    if (g.to_s - g.from_s > (g.lock ? kLongestLockS : kLongestCapS)) {
      problems.push_back({p + "/to_s", g.lock ? "a lock may last at most 24 h"
                                              : "a cap may last at most 31 days"});
      continue;
    }
    if (!g.lock && !(std::isfinite(g.electric_power_max_w) && g.electric_power_max_w > 0.0)) {
      problems.push_back({p + "/electric_power_max_w",
                          "must be a finite number > 0 W (a cap of 0 W is a lock: send lock)"});
      continue;
    }
    if (g.lock) locks.push_back(i);
  }
  if (locks.empty()) return problems;
  // Locks per Danish local day: the pushed ones in time order, with the house file's
  // windows of the same days; overlapping or touching locks count once.
  std::sort(locks.begin(), locks.end(),
            [&](size_t a, size_t b) { return pushed[a].from_s < pushed[b].from_s; });
  struct Lock {
    int64_t from_s, to_s;
    int pushed_index;  // -1: a house-file window
  };
  std::vector<Lock> all;
  for (size_t i : locks) all.push_back({pushed[i].from_s, pushed[i].to_s, static_cast<int>(i)});
  int64_t first = pushed[locks.front()].from_s, last = first;
  for (size_t i : locks) last = std::max(last, pushed[i].to_s);
  for (const GridLimitInterval& g :
       ExpandGridLimitWindows(config, first - kSecondsPerDay, last + kSecondsPerDay)) {
    if (g.lock) all.push_back({g.from_s, g.to_s, -1});
  }
  std::stable_sort(all.begin(), all.end(), [](const Lock& a, const Lock& b) {
    return a.from_s != b.from_s ? a.from_s < b.from_s : a.pushed_index < b.pushed_index;
  });
  std::map<int64_t, int> per_day;
  std::map<int64_t, bool> blamed;
  int64_t merged_until = std::numeric_limits<int64_t>::min();
  for (const Lock& l : all) {
    if (l.from_s <= merged_until) {  // continues the lock before it
      merged_until = std::max(merged_until, l.to_s);
      continue;
    }
    merged_until = l.to_s;
    const int64_t day = LocalDay(l.from_s);
    if (++per_day[day] > config.max_locks_per_day && l.pushed_index >= 0 && !blamed[day]) {
      blamed[day] = true;
      const UtcDateTime d = UtcFromUnixSeconds(day * kSecondsPerDay);
      char text[160];
      std::snprintf(text, sizeof text,
                    "lock %d on %04d-%02d-%02d (Danish time), with the house file's windows: at "
                    "most max_locks_per_day = %d",
                    per_day[day], d.year, d.month, d.day, config.max_locks_per_day);
      problems.push_back({prefix + "/" + std::to_string(l.pushed_index), text});
    }
  }
  return problems;
}

std::string DanishClockTime(int64_t time_s) {
  const int64_t local_s = time_s + CopenhagenUtcOffsetS(time_s);
  const int64_t in_day = local_s - FloorToMultiple(local_s, kSecondsPerDay);
  char text[8];
  std::snprintf(text, sizeof text, "%02d:%02d", static_cast<int>(in_day / 3600),
                static_cast<int>(in_day % 3600 / 60));
  return text;
}

CappedSupply LimitSupplyToElectricCap(const HeatPumpConfig& hp, double cap_w,
                                      double requested_supply_k, double lowest_supply_k,
                                      double ambient_k,
                                      const std::function<double(double)>& heat_w_at_supply) {
  CappedSupply out;
  out.supply_temperature_k = requested_supply_k;
  if (cap_w < hp.electric_power_min_w) {
    out.off = true;
    out.fits = false;
    return out;
  }
  const HeatPumpModel pump(hp);
  auto electric_w = [&](double supply_k) {
    const double cop = supply_k / std::max(supply_k - ambient_k, kMinimumLiftK);
    const double heat_w = heat_w_at_supply(supply_k);
    if (heat_w <= pump.MinHeatPowerW(cop)) return hp.electric_power_min_w;
    if (heat_w >= pump.MaxHeatPowerW(cop)) return hp.electric_power_max_w;
    StatusOr<double> e = pump.ElectricPowerForHeatW(heat_w, cop);
    return e.ok() ? std::clamp(*e, hp.electric_power_min_w, hp.electric_power_max_w)
                  : hp.electric_power_max_w;
  };
  out.electric_power_w = electric_w(requested_supply_k);
  if (cap_w >= hp.electric_power_max_w || out.electric_power_w <= cap_w) return out;
  out.lowered = true;
  double lo = std::clamp(lowest_supply_k, KelvinFromCelsius(hp.supply_temperature_min_c),
                         requested_supply_k);
  if (electric_w(lo) > cap_w) {
    out.fits = false;
    out.supply_temperature_k = lo;
    out.electric_power_w = electric_w(lo);
    return out;
  }
  double hi = requested_supply_k;  // electric_w(lo) <= cap < electric_w(hi), rising in between
  for (int k = 0; k < 60 && hi - lo > 1e-6; ++k) {
    const double mid = 0.5 * (lo + hi);
    (electric_w(mid) <= cap_w ? lo : hi) = mid;
  }
  out.supply_temperature_k = lo;
  out.electric_power_w = electric_w(lo);
  return out;
}

double HeatUnderElectricCapW(const HeatPumpConfig& hp, double cap_w, double ambient_k) {
  if (!(cap_w < hp.electric_power_max_w)) return kInfinity;
  const double supply_k = KelvinFromCelsius(hp.supply_temperature_max_c);
  const double cop = supply_k / std::max(supply_k - ambient_k, kMinimumLiftK);
  return HeatPumpModel(hp).HeatPowerW(std::max(cap_w, hp.electric_power_min_w), cop);
}

std::string ApplyGridLimits(const HouseConfig& house, const std::vector<GridLimitInterval>& limits,
                            int64_t slot_s, int64_t slot_end_s, const GridCapContext& context,
                            Setpoints* s) {
  if (limits.empty()) return "";
  auto switch_off = [&](const std::string& why) {
    const bool was_on = s->heat_pump_on;
    s->heat_pump_on = false;
    s->valves_open.assign(house.rooms.size(), false);
    s->supply_temperature_k = KelvinFromCelsius(house.heat_pump.supply_temperature_min_c);
    s->reason = s->reason.empty() ? why : why + "; " + s->reason;  // the lock first
    return was_on ? why + ": heat pump off" : why;
  };
  if (const std::optional<int64_t> until = LockOverlapping(limits, slot_s, slot_end_s)) {
    return switch_off("grid lock until " + DanishClockTime(*until));
  }
  const ElectricCap cap = ElectricCapOverlapping(limits, slot_s, slot_end_s);
  if (!(cap.electric_power_max_w < kInfinity) || !s->heat_pump_on) return "";
  const double cap_w = cap.electric_power_max_w;
  const std::string until = DanishClockTime(cap.until_s);
  char text[240];
  if (cap_w < house.heat_pump.electric_power_min_w) {
    std::snprintf(text, sizeof text,
                  "grid cap %.0f W until %s is below the heat pump's minimum electric power", cap_w,
                  until.c_str());
    return switch_off(text);
  }
  const double requested_k = s->supply_temperature_k;
  auto limit = [&](double lowest_k) {
    return LimitSupplyToElectricCap(
        house.heat_pump, cap_w, requested_k, lowest_k, context.ambient_k,
        [&](double supply_k) { return context.heat_w(s->valves_open, supply_k); });
  };
  CappedSupply capped = limit(context.lowest_supply_k);
  // Too much heat even at the lowest supply the compressor keeps running at: close the
  // warmest rooms' valves first, then (the cap wins) lower the supply further.
  int closed = 0;
  for (size_t k = 0; !capped.fits && k < context.closable_rooms.size(); ++k) {
    const int room = context.closable_rooms[k];
    if (room < 0 || room >= static_cast<int>(s->valves_open.size()) || !s->valves_open[room] ||
        std::count(s->valves_open.begin(), s->valves_open.end(), true) <= 1) {
      continue;
    }
    s->valves_open[room] = false;
    ++closed;
    capped = limit(context.lowest_supply_k);
  }
  if (!capped.fits) capped = limit(0.0);
  if (!capped.lowered && closed == 0) return "";
  s->supply_temperature_k = capped.supply_temperature_k;
  std::snprintf(text, sizeof text, "grid cap %.0f W until %s: supply %.1f C", cap_w, until.c_str(),
                CelsiusFromKelvin(capped.supply_temperature_k));
  std::string note = text;
  if (closed > 0) note += ", " + std::to_string(closed) + " valve(s) closed";
  std::snprintf(text, sizeof text, " (%.0f W electric%s)", capped.electric_power_w,
                capped.fits ? "" : ", the most the heat pump's lowest supply allows");
  return note + text;
}

}  // namespace heatmpc
