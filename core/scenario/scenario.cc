#include "core/scenario/scenario.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc {
namespace {

// The series' problems, named by the scenario's field ("weather", "prices/12").
template <typename Point>
void CheckSeries(const std::vector<Point>& points, const std::string& name, int64_t start_s,
                 int64_t end_s, bool required, FieldProblems* problems) {
  if (points.empty()) {
    if (required) problems->push_back({name, "is empty"});
    return;
  }
  for (size_t i = 1; i < points.size(); ++i) {
    if (points[i].time_s <= points[i - 1].time_s) {
      problems->push_back({name + "/" + std::to_string(i),
                           "not strictly increasing at " + FormatTime(points[i].time_s)});
      return;
    }
  }
  if (points.front().time_s > start_s || points.back().time_s < end_s - 3600) {
    problems->push_back({name, "covers " + FormatTime(points.front().time_s) + " .. " +
                                   FormatTime(points.back().time_s) +
                                   ", not the whole simulated period"});
  }
}

}  // namespace

FieldProblems ValidateScenario(const Scenario& s, int room_count) {
  FieldProblems problems;
  if (s.end_time_s <= s.start_time_s) problems.push_back({"end_time_s", "is not after start"});
  CheckSeries(s.weather, "weather", s.start_time_s, s.end_time_s, true, &problems);
  CheckSeries(s.prices, "prices", s.start_time_s, s.end_time_s, true, &problems);
  CheckSeries(s.pv, "pv", s.start_time_s, s.end_time_s, false, &problems);
  for (size_t i = 0; i < s.weather.size(); ++i) {
    const WeatherPoint& w = s.weather[i];
    if (!std::isfinite(w.outdoor_temperature_k) || !std::isfinite(w.solar_irradiance_w_m2) ||
        w.solar_irradiance_w_m2 < 0.0) {
      problems.push_back({"weather/" + std::to_string(i),
                          "value not finite or negative at " + FormatTime(w.time_s)});
      break;
    }
  }
  for (size_t i = 0; i < s.prices.size(); ++i) {
    if (!std::isfinite(s.prices[i].price_dkk_per_kwh)) {
      problems.push_back({"prices/" + std::to_string(i), "price not finite"});
      break;
    }
  }
  if (s.references.empty() || s.references.front().time_s > s.start_time_s) {
    problems.push_back({"references", "no room references at the scenario start"});
  }
  for (size_t i = 0; i < s.references.size(); ++i) {
    const ReferenceChange& r = s.references[i];
    if (static_cast<int>(r.references_k.size()) != room_count) {
      problems.push_back({"references/" + std::to_string(i),
                          "has " + std::to_string(r.references_k.size()) +
                              " rooms, the house has " + std::to_string(room_count)});
      break;
    }
  }
  return problems;
}

WeatherPoint WeatherAt(const std::vector<WeatherPoint>& weather, int64_t time_s) {
  if (weather.empty()) return WeatherPoint{time_s, 0.0, 0.0};
  if (time_s <= weather.front().time_s)
    return {time_s, weather.front().outdoor_temperature_k, weather.front().solar_irradiance_w_m2};
  if (time_s >= weather.back().time_s)
    return {time_s, weather.back().outdoor_temperature_k, weather.back().solar_irradiance_w_m2};
  auto next = std::upper_bound(weather.begin(), weather.end(), time_s,
                               [](int64_t t, const WeatherPoint& p) { return t < p.time_s; });
  const WeatherPoint& b = *next;
  const WeatherPoint& a = *(next - 1);
  const double f =
      static_cast<double>(time_s - a.time_s) / static_cast<double>(b.time_s - a.time_s);
  return {time_s, a.outdoor_temperature_k + f * (b.outdoor_temperature_k - a.outdoor_temperature_k),
          a.solar_irradiance_w_m2 + f * (b.solar_irradiance_w_m2 - a.solar_irradiance_w_m2)};
}

double PriceAt(const std::vector<PricePoint>& prices, int64_t time_s) {
  if (prices.empty()) return 0.0;
  auto next = std::upper_bound(prices.begin(), prices.end(), time_s,
                               [](int64_t t, const PricePoint& p) { return t < p.time_s; });
  if (next == prices.begin()) return prices.front().price_dkk_per_kwh;
  return (next - 1)->price_dkk_per_kwh;
}

double PvAt(const std::vector<PvPoint>& pv, int64_t time_s) {
  if (pv.empty()) return 0.0;
  if (time_s <= pv.front().time_s) return pv.front().pv_power_w;
  if (time_s >= pv.back().time_s) return pv.back().pv_power_w;
  auto next = std::upper_bound(pv.begin(), pv.end(), time_s,
                               [](int64_t t, const PvPoint& p) { return t < p.time_s; });
  const PvPoint& b = *next;
  const PvPoint& a = *(next - 1);
  const double f =
      static_cast<double>(time_s - a.time_s) / static_cast<double>(b.time_s - a.time_s);
  return a.pv_power_w + f * (b.pv_power_w - a.pv_power_w);
}

const std::vector<double>& ReferencesAt(const Scenario& scenario, int64_t time_s) {
  // The last change at or before time_s (the first when all are later); a schedule makes
  // hundreds of changes, so search rather than scan.
  auto after = std::upper_bound(scenario.references.begin(), scenario.references.end(), time_s,
                                [](int64_t t, const ReferenceChange& r) { return t < r.time_s; });
  if (after == scenario.references.begin()) return after->references_k;
  return std::prev(after)->references_k;
}

Status ApplySchedule(const ReferenceSchedule& schedule, int room_count, Scenario* scenario) {
  if (Status s = ProblemsStatus("schedule", ValidateReferenceSchedule(schedule, room_count));
      !s.ok()) {
    return s;
  }
  if (scenario->references.empty()) return InvalidArgument("the scenario has no references");
  constexpr int64_t kEvaluateEveryS = 60;
  std::vector<ReferenceChange> scheduled;
  for (int64_t t = scenario->start_time_s; t <= scenario->end_time_s; t += kEvaluateEveryS) {
    const ReferenceChange& manual_change = [&]() -> const ReferenceChange& {
      const ReferenceChange* c = &scenario->references.front();
      for (const ReferenceChange& r : scenario->references) {
        if (r.time_s <= t) c = &r;
      }
      return *c;
    }();
    if (static_cast<int>(manual_change.references_k.size()) != room_count) {
      return InvalidArgument("the scenario's references need one value per room");
    }
    std::vector<ManualReference> manual;
    // The scenario's first references are the defaults the schedule starts from, as if
    // set before it; a later change holds until the next switch point, like a PUT.
    const int64_t set_s = &manual_change == &scenario->references.front()
                              ? std::numeric_limits<int64_t>::min()
                              : manual_change.time_s;
    for (double r : manual_change.references_k) manual.push_back({r, set_s});
    std::vector<double> now = ReferencesInForce(schedule, manual, t);
    if (scheduled.empty() || scheduled.back().references_k != now) {
      scheduled.push_back({t, std::move(now)});
    }
  }
  scenario->references = std::move(scheduled);
  scenario->references_scheduled = true;
  return Status::Ok();
}

std::vector<ReferenceChange> UniformReferences(int room_count, int64_t start_time_s,
                                               double reference_c, int64_t change_time_s,
                                               double second_reference_c) {
  std::vector<ReferenceChange> changes;
  changes.push_back(
      {start_time_s, std::vector<double>(room_count, KelvinFromCelsius(reference_c))});
  if (change_time_s > start_time_s) {
    changes.push_back(
        {change_time_s, std::vector<double>(room_count, KelvinFromCelsius(second_reference_c))});
  }
  return changes;
}

}  // namespace heatmpc
