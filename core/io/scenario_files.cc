#include "core/io/scenario_files.h"

#include <filesystem>

#include "core/io/time_series_files.h"
#include "core/common/time.h"
#include "core/scenario/synthetic_winter.h"

namespace heatmpc {
namespace {

constexpr const char* kIwecFile = "weather-dk-iwec/DNK_Copenhagen.061800_IWEC.epw";
constexpr const char* kDtuJanuary2021 = "weather-dk-measured-dtu-lyngby/dtu_2021_01_hourly.csv";
constexpr const char* kDk2Prices = "prices-dk2-2020-2022/Elspotprices_DK2_winters_2020-2022.csv";
constexpr int64_t kJanuary2021S = 1609459200;  // 2021-01-01T00:00:00Z

std::string DataPath(const ScenarioRequest& r, const char* relative) {
  return r.shared_data_dir + "/" + relative;
}

StatusOr<std::vector<PricePoint>> Dk2Prices(const ScenarioRequest& r) {
  return ReadElspotPrices(DataPath(r, kDk2Prices), "DK2");
}

}  // namespace

StatusOr<Scenario> BuildScenario(const ScenarioRequest& request, const HouseConfig& house) {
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
    const std::string epw = DataPath(request, kIwecFile);
    const std::string prices = DataPath(request, kDk2Prices);
    Scenario s;
    if (!request.shared_data_dir.empty() && std::filesystem::exists(epw) &&
        std::filesystem::exists(prices)) {
      StatusOr<std::vector<WeatherPoint>> weather = ReadEpwWeather(epw, 2021);
      if (!weather.ok()) return weather.status();
      StatusOr<std::vector<PricePoint>> p = Dk2Prices(request);
      if (!p.ok()) return p.status();
      s.weather = std::move(*weather);
      s.prices = std::move(*p);
      s.description =
          "thesis test (section 10.3) on Copenhagen IWEC typical-year weather (January = 1984, "
          "mapped onto 2021) and DK2 spot prices from 2021-01-01 (Energinet)";
    } else {
      SyntheticWinterOptions o;
      o.seed = request.seed;
      o.days = days;
      s = GenerateSyntheticWinter(o);
      s.description = "thesis test (section 10.3) on the synthetic winter (seed " +
                      std::to_string(request.seed) + "; shared data not found)";
    }
    s.name = "thesis";
    s.start_time_s = start;
    s.end_time_s = start + static_cast<int64_t>(days) * kSecondsPerDay;
    s.references =
        UniformReferences(rooms, start, 20.0, days > 14 ? start + 14 * kSecondsPerDay : 0, 22.0);
    return s;
  }

  if (request.name == "dtu-2021-01") {
    if (request.shared_data_dir.empty()) {
      return NotFound("scenario dtu-2021-01 needs the shared data folder (--data-dir)");
    }
    const int days = request.days > 0 ? request.days : 27;
    if (days > 27) {
      return InvalidArgument(
          "dtu-2021-01 has weather for days 1-27 only (the file ends on 28 Jan)");
    }
    StatusOr<NamedColumnTable> table = ReadNamedColumnCsv(DataPath(request, kDtuJanuary2021),
                                                          "Time(utc)", {"air_temperature", "GHI"});
    if (!table.ok()) return table.status();
    const int64_t start = kJanuary2021S;
    const int64_t data_end = start + 27 * kSecondsPerDay + 10 * 3600;  // last full hours
    StatusOr<std::vector<WeatherPoint>> weather =
        WeatherFromColumns(*table, "air_temperature", "GHI", start, data_end);
    if (!weather.ok()) return weather.status();
    StatusOr<std::vector<PricePoint>> prices = Dk2Prices(request);
    if (!prices.ok()) return prices.status();
    Scenario s;
    s.name = "dtu-2021-01";
    s.description =
        "measured weather DTU Lyngby January 2021 (DTU Construct station) and DK2 spot "
        "prices (Energinet), days 1-" +
        std::to_string(days);
    s.start_time_s = start;
    s.end_time_s = start + static_cast<int64_t>(days) * kSecondsPerDay;
    s.weather = std::move(*weather);
    s.prices = std::move(*prices);
    s.references = UniformReferences(rooms, start, default_c);
    return s;
  }
  return InvalidArgument("unknown scenario '" + request.name +
                         "' (known: thesis, synthetic, dtu-2021-01)");
}

}  // namespace heatmpc
