#include "service/forecast_buffer.h"

#include <algorithm>
#include <vector>

namespace heatmpc::service {
namespace {

template <typename Point>
void ReplaceFrom(std::vector<Point>* points, const std::vector<Point>& incoming) {
  if (incoming.empty()) return;
  const int64_t first_s = incoming.front().time_s;
  points->erase(std::remove_if(points->begin(), points->end(),
                               [&](const Point& p) { return p.time_s >= first_s; }),
                points->end());
  points->insert(points->end(), incoming.begin(), incoming.end());
}

template <typename Point>
std::vector<Point> Window(const std::vector<Point>& points, int64_t from_s, int64_t to_s) {
  std::vector<Point> out;
  for (const Point& p : points) {
    if (p.time_s >= from_s && p.time_s < to_s) out.push_back(p);
  }
  return out;
}

template <typename Point>
void Drop(std::vector<Point>* points, int64_t before_s) {
  points->erase(std::remove_if(points->begin(), points->end(),
                               [&](const Point& p) { return p.time_s < before_s; }),
                points->end());
}

}  // namespace

void ForecastBuffer::Replace(const ParsedForecast& forecast) {
  ReplaceFrom(&all_.weather, forecast.weather);
  ReplaceFrom(&all_.prices, forecast.prices);
  ReplaceFrom(&all_.pv, forecast.pv);
}

void ForecastBuffer::Restore(ForecastKind kind, int64_t time_s, double value_a, double value_b) {
  switch (kind) {
    case ForecastKind::kWeather:
      all_.weather.push_back({time_s, value_a, value_b});
      break;
    case ForecastKind::kPrices:
      all_.prices.push_back({time_s, value_a});
      break;
    case ForecastKind::kPv:
      all_.pv.push_back({time_s, value_a});
      break;
  }
}

void ForecastBuffer::NoteIssued(int64_t issued_at_s) {
  all_.issued_at_s = std::max(all_.issued_at_s, issued_at_s);
}

Forecasts ForecastBuffer::WindowFor(int64_t slot_s) const {
  Forecasts f;
  f.issued_at_s = all_.issued_at_s;
  f.weather = Window(all_.weather, slot_s - 3600, slot_s + kWindowAheadS);
  f.prices = Window(all_.prices, slot_s - kKeepBehindS, slot_s + kWindowAheadS);
  f.pv = Window(all_.pv, slot_s - 3600, slot_s + kWindowAheadS);
  return f;
}

void ForecastBuffer::DropBefore(int64_t before_s) {
  Drop(&all_.weather, before_s);
  Drop(&all_.prices, before_s);
  Drop(&all_.pv, before_s);
}

}  // namespace heatmpc::service
