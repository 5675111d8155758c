// The weather and price file readers (core/io/time_series_files.h): the input is written
// to a file and read as a named-column CSV (the DTU station layout, ',' and ';' with
// decimal comma), a time,value CSV, an EPW file and an Elspotprices export; its first
// line is also read as a time by both time parsers (ParseUtcTime of the files, ParseTime
// of the API). What a reader accepts must be sorted, as the header promises.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/common/time.h"
#include "core/io/time_series_files.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

template <typename Points>
void CheckSorted(const Points& points, bool strictly, const char* what) {
  for (size_t i = 1; i < points.size(); ++i) {
    if (points[i].time_s < points[i - 1].time_s ||
        (strictly && points[i].time_s == points[i - 1].time_s)) {
      heatmpc::fuzz::Finding(std::string(what) + " returned points out of order");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = heatmpc::fuzz::Text(data, size);
  std::string first, rest;
  heatmpc::fuzz::SplitFirstLine(text, &first, &rest);
  if (auto t = heatmpc::ParseUtcTime(first)) (void)heatmpc::FormatTime(*t);
  if (auto t = heatmpc::ParseTime(first)) {
    // What the API reads it writes back; the written form must read as the same time
    // (years 0000-9999: ParseTime reads four-digit years, an offset may step outside).
    const std::string written = heatmpc::FormatTime(*t);
    if (written.size() == 20 && written[0] != '-' && heatmpc::ParseTime(written) != t) {
      heatmpc::fuzz::Finding("ParseTime(FormatTime(t)) != t for " + written);
    }
  }

  const std::string path = heatmpc::fuzz::WriteTempFile("input.csv", text);
  auto table = heatmpc::ReadNamedColumnCsv(path, "Time(utc)", {"air_temperature", "GHI"});
  if (table.ok()) {
    for (size_t i = 1; i < table->time_s.size(); ++i) {
      if (table->time_s[i] < table->time_s[i - 1]) heatmpc::fuzz::Finding("table out of order");
    }
    auto weather =
        heatmpc::WeatherFromColumns(*table, "air_temperature", "GHI", INT64_MIN / 2, INT64_MAX / 2);
    if (weather.ok()) {
      CheckSorted(*weather, false, "WeatherFromColumns");
      for (const heatmpc::WeatherPoint& w : *weather) {
        if (!std::isfinite(w.outdoor_temperature_k) || !std::isfinite(w.solar_irradiance_w_m2)) {
          heatmpc::fuzz::Finding("WeatherFromColumns filled a gap with a value not finite");
        }
      }
    }
  }
  (void)heatmpc::ReadNamedColumnCsv(path, "HourUTC", {"SpotPriceDKK"}, {';', true});
  if (auto points = heatmpc::ReadTimeValueCsv(path); points.ok()) {
    CheckSorted(*points, true, "ReadTimeValueCsv");
  }
  if (auto weather = heatmpc::ReadEpwWeather(path, 2021); weather.ok()) {
    CheckSorted(*weather, false, "ReadEpwWeather");
  }
  if (auto prices = heatmpc::ReadElspotPrices(path, "DK2"); prices.ok()) {
    CheckSorted(*prices, true, "ReadElspotPrices");
  }
  return 0;
}
