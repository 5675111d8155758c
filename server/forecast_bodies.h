#pragma once
// The simulated forecasts as the REST and MQTT forecast bodies carry them
// ({"issued_at", "points"}; API.md, forecasts), for the programs that drive a house from
// the plant twin: plant_driver (serve --demo, bench server), bench fleet and bench mqtt.

#include <cstdint>
#include <nlohmann/json.hpp>

#include "core/signals/signals.h"

namespace heatmpc::cli {

struct ForecastBodies {
  // Each {"issued_at": ..., "points": [...]}; the points may be empty (nothing to send).
  nlohmann::json weather, prices, pv;
  bool has_weather() const { return !weather["points"].empty(); }
  bool has_prices() const { return !prices["points"].empty(); }
  bool has_pv() const { return !pv["points"].empty(); }
};

// issued_at is the forecast's own time, or now_s when it has none.
ForecastBodies ForecastBodiesFor(const Forecasts& f, int64_t now_s);

}  // namespace heatmpc::cli
