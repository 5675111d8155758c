#pragma once
// A closed-loop test scenario: the true weather, prices and PV the plant lives through,
// and the room references the occupants ask for. Built by the synthetic generator
// (synthetic_winter.h) or from real files (core/io/scenario_files.h).
//
// All series are hourly and sorted by time; a point holds for the hour starting at
// time_s (prices) or is the value at that time, linearly interpolated in between
// (weather, PV). Series must cover [start_time_s, end_time_s]; forecasts are cut where
// the series end, so data past end_time_s lets forecasts look ahead.
//
// Thread-safety: a plain value.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/signals/reference_schedule.h"
#include "core/signals/signals.h"

namespace heatmpc {

// From time_s on, every room's reference is references_k[room] (house order).
struct ReferenceChange {
  int64_t time_s = 0;
  std::vector<double> references_k;
};

struct Scenario {
  std::string name;
  std::string description;  // where the data came from, for people and reports
  int64_t start_time_s = 0;
  int64_t end_time_s = 0;
  std::vector<WeatherPoint> weather;        // truth, hourly
  std::vector<PricePoint> prices;           // day-ahead spot price, hourly, DKK/kWh
  std::vector<PvPoint> pv;                  // optional; empty: PV from irradiance (house solar)
  std::vector<ReferenceChange> references;  // sorted; the first at or before start
  // The references follow a schedule the occupants set in advance (ApplySchedule), so a
  // controller that looks ahead may be told them before they are in force; otherwise
  // each change is news when it happens.
  bool references_scheduled = false;

  double duration_s() const { return static_cast<double>(end_time_s - start_time_s); }
};

// Checks coverage, ordering and finiteness: every problem, each named by the scenario's
// field ("weather", "prices/12", "references/3") with the time where one applies.
FieldProblems ValidateScenario(const Scenario& scenario, int room_count);

// Linear interpolation of the weather at time_s (clamped at the ends).
WeatherPoint WeatherAt(const std::vector<WeatherPoint>& weather, int64_t time_s);
// The price of the hour containing time_s (the last point at or before it).
double PriceAt(const std::vector<PricePoint>& prices, int64_t time_s);
// Linear interpolation of PV power (clamped at the ends).
double PvAt(const std::vector<PvPoint>& pv, int64_t time_s);
// The references in force at time_s.
const std::vector<double>& ReferencesAt(const Scenario& scenario, int64_t time_s);

// Replaces scenario->references by those in force under schedule from start to end, the
// scenario's own references acting as the manual ones (ReferencesInForce), evaluated every
// minute (the plant's step), and marks them scheduled.
Status ApplySchedule(const ReferenceSchedule& schedule, int room_count, Scenario* scenario);

// Every room at reference_c from start, then (if change_after_s > 0) second_c.
std::vector<ReferenceChange> UniformReferences(int room_count, int64_t start_time_s,
                                               double reference_c, int64_t change_time_s = 0,
                                               double second_reference_c = 0.0);

}  // namespace heatmpc
