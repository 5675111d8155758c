// heatmpc simulate --via-http URL: the plant simulator drives a house through a running
// server instead of an in-process controller, so the whole service (validation, storage,
// the clock, ControlLoop) is exercised as a home-automation system would use it.
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "core/common/time.h"
#include "server/commands.h"
#include "server/plant_driver.h"

namespace heatmpc::cli {

int SimulateViaHttp(const std::string& url, const std::string& token, const std::string& house_id,
                    const HouseConfig& house, int days, uint64_t seed,
                    double reference_change_probability, const std::string& start) {
  // The driver applies the setpoints' plain fields (heat pump on, supply, valves), not the
  // profile's commands: a plant with another installation profile would never run its pump.
  // Such a house is driven end to end through MQTT (heatmpc bench mqtt) instead.
  if (house.actuation.HasInstallationProfile()) {
    return UsageError("simulate",
                      std::string("--via-http drives the plain setpoints only, and the house's "
                                  "/actuation is heat pump '") +
                          HeatPumpActuationName(house.actuation.heat_pump) + "', valves '" +
                          ValveActuationName(house.actuation.valves) +
                          "': drive an installation profile with heatmpc bench mqtt "
                          "(docs/home-automation.md)");
  }
  // Only plain http://host:port is accepted: the server binds loopback by default.
  const std::string prefix = "http://";
  std::string rest = url.rfind(prefix, 0) == 0 ? url.substr(prefix.size()) : "";
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  const auto colon = rest.rfind(':');
  if (rest.empty() || colon == std::string::npos || colon == 0 || colon + 1 == rest.size()) {
    return UsageError("simulate", "--via-http needs http://HOST:PORT, got '" + url + "'");
  }
  char* end = nullptr;
  const long port = std::strtol(rest.c_str() + colon + 1, &end, 10);
  if (*end != '\0' || port < 1 || port > 65535) {
    return UsageError("simulate", "--via-http: bad port in '" + url + "'");
  }
  if (token.empty()) {
    return UsageError("simulate", "--via-http needs a write token: --token or HEATMPC_TOKEN");
  }
  DriveOptions drive;
  drive.host = rest.substr(0, colon);
  drive.port = static_cast<int>(port);
  drive.token = token;
  drive.house_id = house_id;
  drive.days = days;
  drive.seed = seed;
  drive.verbose = false;
  drive.reference_change_probability = reference_change_probability;
  auto fail = [&](const std::string& error) {
    // One JSON line on stdout either way, so a script can read what happened.
    std::printf("%s\n", nlohmann::json{{"via_http", url}, {"house", house_id}, {"error", error}}
                            .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
                            .c_str());
    std::fprintf(stderr, "heatmpc simulate --via-http: %s\n", error.c_str());
    return 1;
  };
  if (!start.empty()) {
    const std::optional<int64_t> t = ParseTime(start);
    if (!t) return UsageError("simulate", "--start: '" + start + "' is not an ISO-8601 time");
    drive.start_time_s = FloorToMultiple(*t, 900);
  } else {
    // Resume after what the server already holds: a slot it has stepped cannot step again.
    const StoredTimeResult stored = NewestStoredTime(drive);
    if (!stored.error.empty()) return fail(stored.error);
    if (stored.newest_s >= drive.start_time_s) {
      drive.start_time_s = FloorToMultiple(stored.newest_s, 900) + 900;
    }
  }
  const DriveResult r = DriveHouseOverHttp(house, drive);
  const nlohmann::json report = {
      {"via_http", url},
      {"house", house_id},
      {"start", FormatTime(drive.start_time_s)},
      {"days", days},
      {"slots", r.slots},
      {"control_steps", r.control_steps},
      {"wall_s", r.wall_s},
      {"reference_changes", r.reference_changes},
      {"heat_pump_switches", r.heat_pump_switches},
      {"mid_hour_switches", r.mid_hour_switches},
      {"changes_after_mid_hour_switch", r.changes_after_mid_hour_switch},
      {"shortest_on_run_s", r.shortest_on_run_s},
      {"shortest_off_run_s", r.shortest_off_run_s},
      {"plant_restart_refusals", r.plant_restart_refusals},
      {"sources", r.sources},
      {"error", r.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.error)}};
  std::printf("%s\n",
              report.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  if (!r.error.empty()) {
    std::fprintf(stderr, "heatmpc simulate --via-http: %s\n", r.error.c_str());
    return 1;
  }
  if (r.control_steps == 0) {
    std::fprintf(stderr,
                 "heatmpc simulate --via-http: the server ran no control step for %d slots "
                 "from %s\n",
                 r.slots, FormatTime(drive.start_time_s).c_str());
    return 1;
  }
  return 0;
}

}  // namespace heatmpc::cli
