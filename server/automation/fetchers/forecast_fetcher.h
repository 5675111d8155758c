#pragma once
// Fetches each house's forecasts on a schedule (docs/home-automation.md): day-ahead prices
// from Energi Data Service with the house's tariffs applied, and the weather from
// Open-Meteo, each only when enabled in the house's forecast sources (house file, or PUT
// .../forecast-sources; service/automation.h). What it fetches goes through the same parsing,
// validation and storage as an uploaded forecast (service::ParseForecast, PutForecast),
// so it is stored and read back like one. A failed fetch keeps the stored forecast, is
// reported (GET .../forecast-sources, health, metrics) and retried with backoff from
// retry_min_s, doubling, up to the refresh interval.
//
// Thread-safety: Start and Stop from one thread; one fetch thread of its own.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "service/automation.h"
#include "service/service.h"

namespace heatmpc::cli {

struct FetcherOptions {
  // Base URLs ("scheme://host[:port]"); tests point them at a local fixture server.
  std::string energi_data_service_url = "https://api.energidataservice.dk";
  std::string open_meteo_url = "https://api.open-meteo.com";
  int retry_min_s = 60;  // first retry after a failure; doubles up to the refresh interval
  int timeout_s = 20;    // connect and read timeout of one request
  int tick_ms = 1000;    // how often the schedule is looked at
  std::function<int64_t()> now_s;  // wall clock
};

class ForecastFetcher {
 public:
  using Log = std::function<void(int level, const std::string& message)>;  // 0 info 1 warn 2 err
  ForecastFetcher(service::Service* service, service::Automation* automation,
                  FetcherOptions options, Log log);
  ~ForecastFetcher();
  void Start();
  void Stop();

  // One fetch of one kind ("prices" or "weather") for the house, now; the report it made.
  // Used by the schedule and by tests.
  service::FetchReport FetchNow(const service::HouseRuntime& house, const std::string& kind);

 private:
  void Run();
  // The body to store, or a failure (kUnavailable: the request failed; kMalformed: the
  // answer did not parse).
  StatusOr<std::string> Get(const std::string& base_url, const std::string& path);

  service::Service* const service_;
  service::Automation* const automation_;
  const FetcherOptions options_;
  const Log log_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;  // GUARDED_BY(mutex_)
};

}  // namespace heatmpc::cli
