#include "core/io/scenario_files.h"

#include <filesystem>

#include "core/common/time.h"
#include "core/io/time_series_files.h"
#include "core/scenario/synthetic_winter.h"
#include "core/signals/tariffs.h"

namespace heatmpc {
namespace {

constexpr const char* kIwecFile = "weather-dk-iwec/DNK_Copenhagen.061800_IWEC.epw";
constexpr const char* kDtuJanuary2021 = "weather-dk-measured-dtu-lyngby/dtu_2021_01_hourly.csv";
constexpr const char* kDtuDecember2024 = "weather-dk-measured-dtu-lyngby/dtu_2024_12_hourly.csv";
constexpr const char* kDk2Prices = "prices-dk2-2020-2022/Elspotprices_DK2_winters_2020-2022.csv";
constexpr const char* kDk1Dk2Prices2024 =
    "prices-dk1-dk2-2024/Elspotprices_DK1_DK2_2024_winter.csv";
constexpr int64_t kJanuary2021S = 1609459200;   // 2021-01-01T00:00:00Z
constexpr int64_t kDecember2024S = 1733097600;  // 2024-12-02T00:00:00Z

// The path of a data file the scenario needs; a missing data folder or file is an error
// naming it, never a silent substitute.
StatusOr<std::string> DataFile(const ScenarioRequest& r, const char* relative) {
  if (r.shared_data_dir.empty()) {
    return NotFound(std::string("scenario ") + r.name + " needs its data folder (--data-dir)");
  }
  const std::string path = r.shared_data_dir + "/" + relative;
  if (!std::filesystem::exists(path)) {
    return NotFound("scenario " + r.name + " needs " + path + " (not found)");
  }
  return path;
}

// A measured DTU Lyngby month with the area's spot prices, every room at the default
// reference, `days` days from start_s.
StatusOr<Scenario> MeasuredMonth(const ScenarioRequest& r, const HouseConfig& house,
                                 const char* weather_file, const char* prices_file,
                                 const char* area, int64_t start_s, int max_days,
                                 int64_t data_end_s, const std::string& description) {
  const int days = r.days > 0 ? r.days : max_days;
  if (days > max_days) {
    return InvalidArgument(r.name + " has weather for " + std::to_string(max_days) + " days only");
  }
  StatusOr<std::string> weather_path = DataFile(r, weather_file);
  if (!weather_path.ok()) return weather_path.status();
  StatusOr<std::string> prices_path = DataFile(r, prices_file);
  if (!prices_path.ok()) return prices_path.status();
  StatusOr<NamedColumnTable> table =
      ReadNamedColumnCsv(*weather_path, "Time(utc)", {"air_temperature", "GHI"});
  if (!table.ok()) return table.status();
  StatusOr<std::vector<WeatherPoint>> weather =
      WeatherFromColumns(*table, "air_temperature", "GHI", start_s, data_end_s);
  if (!weather.ok()) return weather.status();
  StatusOr<std::vector<PricePoint>> prices = ReadElspotPrices(*prices_path, area);
  if (!prices.ok()) return prices.status();
  Scenario s;
  s.name = r.name;
  s.description = description + ", days 1-" + std::to_string(days);
  s.start_time_s = start_s;
  s.end_time_s = start_s + static_cast<int64_t>(days) * kSecondsPerDay;
  s.weather = std::move(*weather);
  s.prices = std::move(*prices);
  s.references = UniformReferences(static_cast<int>(house.rooms.size()), start_s,
                                   house.comfort.default_reference_c);
  return s;
}

StatusOr<Scenario> BuildScenarioFromData(const ScenarioRequest& request, const HouseConfig& house) {
  const int rooms = static_cast<int>(house.rooms.size());
  const double default_c = house.comfort.default_reference_c;
  if (request.days < 0 || request.days > 60) return InvalidArgument("days must be in 1..60");

  if (request.name == "synthetic") {
    SyntheticWinterOptions o;
    o.seed = request.seed;
    o.days = request.days > 0 ? request.days : 28;
    Scenario s = GenerateSyntheticWinter(o);
    s.references = UniformReferences(rooms, s.start_time_s, default_c);
    return s;
  }

  if (request.name == "thesis") {
    const int days = request.days > 0 ? request.days : 28;
    const int64_t start = kJanuary2021S;
    StatusOr<std::string> epw = DataFile(request, kIwecFile);
    if (!epw.ok()) return epw.status();
    StatusOr<std::string> prices_path = DataFile(request, kDk2Prices);
    if (!prices_path.ok()) return prices_path.status();
    StatusOr<std::vector<WeatherPoint>> weather = ReadEpwWeather(*epw, 2021);
    if (!weather.ok()) return weather.status();
    StatusOr<std::vector<PricePoint>> prices = ReadElspotPrices(*prices_path, "DK2");
    if (!prices.ok()) return prices.status();
    Scenario s;
    s.weather = std::move(*weather);
    s.prices = std::move(*prices);
    s.description =
        "thesis test (section 10.3) on Copenhagen IWEC typical-year weather (January = 1984, "
        "mapped onto 2021) and DK2 spot prices from 2021-01-01 (Energinet)";
    s.name = "thesis";
    s.start_time_s = start;
    s.end_time_s = start + static_cast<int64_t>(days) * kSecondsPerDay;
    s.references =
        UniformReferences(rooms, start, 20.0, days > 14 ? start + 14 * kSecondsPerDay : 0, 22.0);
    return s;
  }

  if (request.name == "dtu-2021-01") {
    // The weather file ends on 28 January at 11:00 UTC: days 1-27 have full data.
    return MeasuredMonth(request, house, kDtuJanuary2021, kDk2Prices, "DK2", kJanuary2021S, 27,
                         kJanuary2021S + 27 * kSecondsPerDay + 10 * 3600,
                         "measured weather DTU Lyngby January 2021 (DTU Construct station) and "
                         "DK2 spot prices (Energinet)");
  }
  if (request.name == "dtu-2024-12") {
    // The weather file runs 1 Dec 08:00 to 1 Jan 07:00 UTC and the prices to 31 Dec 22:00:
    // 2 December to 30 December holds both (28 days).
    return MeasuredMonth(request, house, kDtuDecember2024, kDk1Dk2Prices2024, "DK2", kDecember2024S,
                         28, kDecember2024S + 29 * kSecondsPerDay,
                         "measured weather DTU Lyngby December 2024 (DTU Construct station) "
                         "and DK2 spot prices (Energinet), from 2 December");
  }
  return InvalidArgument("unknown scenario '" + request.name +
                         "' (known: thesis, synthetic, dtu-2021-01, dtu-2024-12)");
}

}  // namespace

StatusOr<Scenario> BuildScenario(const ScenarioRequest& request, const HouseConfig& house) {
  StatusOr<Scenario> s = BuildScenarioFromData(request, house);
  if (!s.ok()) return s;
  // The data's prices are spot prices: a house with tariffs pays the bill's price, as the
  // server stores a fetched one (docs/prices.md, "The bill's price").
  const TariffConfig& tariffs = house.forecast_sources.tariffs;
  if (tariffs.Any()) {
    for (PricePoint& p : s->prices) {
      p.price_dkk_per_kwh = BillPriceDkkPerKwh(p.price_dkk_per_kwh, p.time_s, tariffs);
    }
    s->description += "; prices with the house file's tariffs";
  }
  return s;
}

}  // namespace heatmpc
