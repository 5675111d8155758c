#include "server/automation/fetchers/forecast_fetcher.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/common/time.h"
#include "core/signals/tariffs.h"
#include "server/automation/fetchers/energi_data_service.h"
#include "server/automation/fetchers/open_meteo.h"
#include "service/wire_input.h"

// Last: <resolv.h> (pulled in by httplib) defines _res, which Eigen uses as a name.
#include <httplib.h>

namespace heatmpc::cli {
namespace {

using nlohmann::json;

// The smallest spacing of consecutive points, s (0 for fewer than two).
template <typename T>
int64_t Resolution(const std::vector<T>& points) {
  int64_t r = 0;
  for (size_t i = 1; i < points.size(); ++i) {
    const int64_t d = points[i].time_s - points[i - 1].time_s;
    if (r == 0 || d < r) r = d;
  }
  return r;
}

}  // namespace

ForecastFetcher::ForecastFetcher(service::Service* service, service::Automation* automation,
                                 FetcherOptions options, Log log)
    : service_(service),
      automation_(automation),
      options_(std::move(options)),
      log_(std::move(log)) {}

ForecastFetcher::~ForecastFetcher() { Stop(); }

void ForecastFetcher::Start() {
  thread_ = std::thread([this] { Run(); });
}

void ForecastFetcher::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ForecastFetcher::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    const int64_t now_s = options_.now_s();
    for (const auto& house : service_->Houses()) {
      const ForecastSourcesConfig config = automation_->Effective(house->house());
      const std::pair<const char*, bool> kinds[] = {{"prices", config.prices.enabled},
                                                    {"weather", config.weather.enabled}};
      for (const auto& [kind, enabled] : kinds) {
        if (!enabled) continue;
        auto report = automation_->Fetch(house->house().id, kind);
        if (report && now_s < report->next_attempt_s) continue;
        FetchNow(*house, kind);
        lock.lock();
        const bool stop = stopping_;
        lock.unlock();
        if (stop) return;
      }
    }
    lock.lock();
    wake_.wait_for(lock, std::chrono::milliseconds(options_.tick_ms), [&] { return stopping_; });
  }
}

StatusOr<std::string> ForecastFetcher::Get(const std::string& base_url, const std::string& path) {
  httplib::Client client(base_url);
  if (!client.is_valid()) return InvalidArgument("not a usable URL: " + base_url);
  client.set_connection_timeout(options_.timeout_s, 0);
  client.set_read_timeout(options_.timeout_s, 0);
  client.set_follow_location(true);
  httplib::Headers headers = {{"User-Agent", "heatmpc"}, {"Accept", "application/json"}};
  auto response = client.Get(path.c_str(), headers);
  if (!response) {
    return Unavailable("request to " + base_url +
                       " failed: " + httplib::to_string(response.error()));
  }
  if (response->status != 200) {
    return Unavailable("HTTP " + std::to_string(response->status) + " from " + base_url + ": " +
                       response->body.substr(0, 200));
  }
  return response->body;
}

service::FetchReport ForecastFetcher::FetchNow(const service::HouseRuntime& const_house,
                                               const std::string& kind) {
  const std::string& id = const_house.house().id;
  auto house = service_->Find(id);
  service::FetchReport report = automation_->Fetch(id, kind).value_or(service::FetchReport{});
  const int64_t now_s = options_.now_s();
  report.last_attempt_s = now_s;
  const ForecastSourcesConfig config = automation_->Effective(const_house.house());
  json points = json::array();
  Status failure;
  double refresh_s = 3600.0;
  int64_t resolution_s = 0;
  if (kind == "prices") {
    refresh_s = config.prices.refresh_interval_s;
    const int64_t from_s = now_s - now_s % 86400;  // today and the next two days, UTC
    const std::string path = DayAheadPricesPath(config.prices.area, from_s, from_s + 3 * 86400);
    report.url = options_.energi_data_service_url + path;
    auto body = Get(options_.energi_data_service_url, path);
    if (!body.ok()) {
      failure = body.status();
    } else if (auto prices = ParseDayAheadPrices(*body, config.prices.area); !prices.ok()) {
      failure = prices.status();
    } else {
      resolution_s = Resolution(*prices);
      for (const SpotPrice& p : *prices) {
        points.push_back({{"time", FormatTime(p.time_s)},
                          {"price_dkk_per_kwh",
                           BillPriceDkkPerKwh(p.spot_dkk_per_kwh, p.time_s, config.tariffs)}});
      }
    }
  } else {
    refresh_s = config.weather.refresh_interval_s;
    const std::string path =
        OpenMeteoPath(config.weather.latitude_deg, config.weather.longitude_deg);
    report.url = options_.open_meteo_url + path;
    auto body = Get(options_.open_meteo_url, path);
    if (!body.ok()) {
      failure = body.status();
    } else if (auto weather = ParseOpenMeteo(*body); !weather.ok()) {
      failure = weather.status();
    } else {
      resolution_s = Resolution(*weather);
      for (const WeatherSample& w : *weather) {
        points.push_back({{"time", FormatTime(w.time_s)},
                          {"outdoor_temperature_c", w.outdoor_temperature_c},
                          {"solar_irradiance_w_m2", w.solar_irradiance_w_m2}});
      }
    }
  }
  if (failure.ok() && house) {
    // Exactly what an upload goes through: the same parsing, limits and storage.
    const json upload = {{"issued_at", FormatTime(now_s)}, {"points", points}};
    service::ParsedForecast parsed;
    const service::ForecastKind forecast_kind =
        kind == "prices" ? service::ForecastKind::kPrices : service::ForecastKind::kWeather;
    const service::ServiceOptions& o = service_->options();
    Status s =
        service::ParseForecast(upload, forecast_kind, o.ranges, o.max_forecast_points, &parsed);
    if (s.ok()) s = house->PutForecast(forecast_kind, parsed);
    if (!s.ok()) {
      failure = Status(s.code(), "the fetched forecast was refused: " + s.message() +
                                     (s.field().empty() ? "" : " (" + s.field() + ")"));
    }
  }
  if (!house) failure = NotFound("house '" + id + "' is gone");
  if (failure.ok()) {
    report.last_success_s = now_s;
    report.last_error.clear();
    report.consecutive_failures = 0;
    ++report.successes_total;
    report.points_stored = points.size();
    report.first_point_s = *ParseTime(points.front()["time"].get<std::string>());
    report.last_point_s = *ParseTime(points.back()["time"].get<std::string>());
    report.resolution_s = resolution_s;
    report.next_attempt_s = now_s + static_cast<int64_t>(refresh_s);
    log_(0, "fetched " + kind + " for house '" + id + "': " + std::to_string(points.size()) +
                " points from " + FormatTime(report.first_point_s) + ", every " +
                std::to_string(resolution_s) + " s");
  } else {
    report.last_error = failure.message();
    ++report.consecutive_failures;
    ++report.failures_total;
    const double backoff_s =
        std::min(refresh_s, options_.retry_min_s * std::pow(2.0, report.consecutive_failures - 1));
    report.next_attempt_s = now_s + static_cast<int64_t>(backoff_s);
    log_(1, "fetching " + kind + " for house '" + id +
                "' failed (the stored forecast stays): " + failure.message() + "; next try in " +
                std::to_string(static_cast<int>(backoff_s)) + " s");
  }
  automation_->ReportFetch(id, kind, report);
  return report;
}

}  // namespace heatmpc::cli
