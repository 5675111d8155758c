// The forecast fetchers' response parsers (server/automation/fetchers/): Open-Meteo's hourly
// weather and Energi Data Service's day-ahead prices, on the same body. A response from outside may
// be anything; an accepted one must give finite values in time order.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "server/automation/fetchers/energi_data_service.h"
#include "server/automation/fetchers/open_meteo.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string body = heatmpc::fuzz::Text(data, size);
  if (auto weather = heatmpc::cli::ParseOpenMeteo(body); weather.ok()) {
    for (size_t i = 0; i < weather->size(); ++i) {
      const auto& w = (*weather)[i];
      if (!std::isfinite(w.outdoor_temperature_c) || !std::isfinite(w.solar_irradiance_w_m2) ||
          w.solar_irradiance_w_m2 < 0.0) {
        heatmpc::fuzz::Finding("Open-Meteo: a value not finite or negative radiation");
      }
      if (i > 0 && w.time_s <= (*weather)[i - 1].time_s) {
        heatmpc::fuzz::Finding("Open-Meteo: hours out of order");
      }
    }
  }
  for (const char* area : {"DK1", "DK2"}) {
    if (auto prices = heatmpc::cli::ParseDayAheadPrices(body, area); prices.ok()) {
      for (size_t i = 0; i < prices->size(); ++i) {
        if (!std::isfinite((*prices)[i].spot_dkk_per_kwh)) {
          heatmpc::fuzz::Finding("Energi Data Service: a price not finite");
        }
        if (i > 0 && (*prices)[i].time_s <= (*prices)[i - 1].time_s) {
          heatmpc::fuzz::Finding("Energi Data Service: periods out of order");
        }
      }
    }
  }
  return 0;
}
