#pragma once
// Readers for the weather and price files users have (see /work/shared/data/README.md for
// real examples). Every reader returns UTC Unix seconds, SI/kelvin values and sorted
// series, and rejects a bad file with a Status naming the file, line and column.
//
// - ReadNamedColumnCsv: a CSV with a header row; picks a time column and value columns by
//   name (e.g. the DTU station files: Time(utc), air_temperature, GHI). Empty cells are
//   missing values (std::nullopt), not errors.
// - ReadTimeValueCsv: plain "time,value" CSV (header optional).
// - ReadEpwWeather: EnergyPlus EPW (dry-bulb temperature field 7, GHI field 14).
// - ReadElspotPrices: Energi Data Service "Elspotprices" CSV (';', decimal comma,
//   HourUTC, PriceArea, SpotPriceDKK in DKK/MWh, rows in descending order).
//
// Times accepted: "YYYY-MM-DD hh:mm[:ss]" or ISO 8601 with 'T' and an optional 'Z'
// (taken as UTC), or a number of seconds since the Unix epoch.
//
// Thread-safety: free functions without shared state.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/signals/signals.h"

namespace heatmpc {

struct NamedColumnTable {
  std::vector<int64_t> time_s;
  std::vector<std::string> names;                           // the requested value columns
  std::vector<std::vector<std::optional<double>>> columns;  // columns[c][row]
};

struct CsvDialect {
  char separator = ',';
  bool decimal_comma = false;  // "978,750000" means 978.75
};

StatusOr<NamedColumnTable> ReadNamedColumnCsv(const std::string& path,
                                              const std::string& time_column,
                                              const std::vector<std::string>& value_columns,
                                              const CsvDialect& dialect = {});

struct TimeValue {
  int64_t time_s = 0;
  double value = 0.0;
};
StatusOr<std::vector<TimeValue>> ReadTimeValueCsv(const std::string& path);

// EPW rows are in local standard time (header field 9, hours east of UTC); row hour h
// covers (h-1):00-h:00 and its radiation is the mean over that hour, so the point is
// stamped at the hour's start, in UTC. A typical-year file has no single year: every row
// is mapped onto `year`.
StatusOr<std::vector<WeatherPoint>> ReadEpwWeather(const std::string& path, int year);

// Prices of one area (e.g. "DK2"), ascending, converted to DKK/kWh.
StatusOr<std::vector<PricePoint>> ReadElspotPrices(const std::string& path,
                                                   const std::string& price_area);

// Weather from two columns (temperature in C, GHI in W/m2) of a table. Missing values are
// filled by linear interpolation over gaps up to max_gap_hours; a longer gap is an error
// naming its start. Negative night-time GHI (pyranometer offset) is clipped to 0.
StatusOr<std::vector<WeatherPoint>> WeatherFromColumns(const NamedColumnTable& table,
                                                       const std::string& temperature_c_column,
                                                       const std::string& ghi_w_m2_column,
                                                       int64_t from_s, int64_t to_s,
                                                       double max_gap_hours = 6.0);

// Parses the accepted time formats; nullopt when the text is none of them.
std::optional<int64_t> ParseUtcTime(const std::string& text);

}  // namespace heatmpc
