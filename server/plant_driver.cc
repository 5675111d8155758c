#include "server/plant_driver.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/scenario/synthetic_winter.h"
#include "core/sim/forecaster.h"
#include "core/sim/plant.h"
#include "server/forecast_bodies.h"
#include "service/wire_output.h"

// Last: <resolv.h> (pulled in by httplib) defines _res, which Eigen uses as a name.
#include <httplib.h>

namespace heatmpc::cli {
namespace {

using nlohmann::json;

// The wire form the API validates (service::MeasurementToJson); pyranometers read slightly
// negative at night and the API refuses negative irradiance, so it is clipped first.
json SampleJson(Measurement m, const HouseConfig& house) {
  if (m.solar_irradiance_w_m2) m.solar_irradiance_w_m2 = std::max(0.0, *m.solar_irradiance_w_m2);
  return service::MeasurementToJson(m, house);
}

bool Send(httplib::Client& client, const std::string& method, const std::string& path,
          const json& body, const httplib::Headers& headers, json* out, std::string* error) {
  const std::string text = body.dump();
  auto res = method == "PUT" ? client.Put(path, headers, text, "application/json")
                             : client.Post(path, headers, text, "application/json");
  if (!res) {
    *error = method + " " + path + ": " + httplib::to_string(res.error());
    return false;
  }
  if (res->status != 200) {
    *error = method + " " + path + ": HTTP " + std::to_string(res->status) + " " + res->body;
    return false;
  }
  if (out) *out = json::parse(res->body, nullptr, false);
  return true;
}

}  // namespace

StoredTimeResult NewestStoredTime(const DriveOptions& o) {
  StoredTimeResult result;
  httplib::Client client(o.host, o.port);
  client.set_read_timeout(30, 0);
  const std::string path = "/api/v1/houses/" + o.house_id;
  auto res = client.Get(path, {{"Authorization", "Bearer " + o.token}});
  if (!res) {
    result.error = "GET " + path + ": " + httplib::to_string(res.error());
    return result;
  }
  if (res->status != 200) {
    result.error = "GET " + path + ": HTTP " + std::to_string(res->status) + " " + res->body;
    return result;
  }
  const json house = json::parse(res->body, nullptr, false);
  const json status = house.is_object() ? house.value("status", json::object()) : json();
  if (!status.is_object()) {
    result.error = "GET " + path + ": the answer has no status object";
    return result;
  }
  for (const char* key : {"last_step", "last_measurement"}) {
    if (!status.contains(key) || !status[key].is_string()) continue;
    if (std::optional<int64_t> t = ParseTime(status[key].get<std::string>())) {
      result.newest_s = std::max(result.newest_s, *t);
    }
  }
  return result;
}

DriveResult DriveHouseOverHttp(const HouseConfig& house, const DriveOptions& o) {
  DriveResult result;
  // Only the setpoints' plain fields are applied (below), which a plant with another
  // installation profile ignores: it would never run its pump.
  if (house.actuation.HasInstallationProfile()) {
    result.error = std::string("the plant driver applies the plain setpoints only, and house '") +
                   house.id + "' has the installation profile heat pump '" +
                   HeatPumpActuationName(house.actuation.heat_pump) + "', valves '" +
                   ValveActuationName(house.actuation.valves) +
                   "': drive it through MQTT with heatmpc bench mqtt";
    return result;
  }
  const auto wall_start = std::chrono::steady_clock::now();
  SyntheticWinterOptions winter;
  winter.seed = o.seed;
  winter.start_time_s = o.start_time_s - o.start_time_s % 86400;
  winter.days = (o.start_time_s - winter.start_time_s) / 86400 + o.days + 1;
  const Scenario scenario = GenerateSyntheticWinter(winter);
  PlantOptions plant_options;
  plant_options.seed = o.seed;
  auto plant = Plant::Create(house, plant_options, o.start_time_s, o.days + 1);
  if (!plant.ok()) {
    result.error = plant.status().message();
    return result;
  }
  ForecastOptions forecast_options;
  forecast_options.seed = o.seed;
  Forecaster forecaster(scenario, house.solar, forecast_options);
  const WeatherPoint w0 = WeatherAt(scenario.weather, o.start_time_s);
  plant->InitialiseSteadyState(
      std::vector<double>(house.rooms.size(), KelvinFromCelsius(house.comfort.default_reference_c)),
      w0.outdoor_temperature_k);

  httplib::Client client(o.host, o.port);
  client.set_read_timeout(600, 0);
  client.set_keep_alive(true);
  client.set_tcp_nodelay(true);
  const httplib::Headers headers = {{"Authorization", "Bearer " + o.token}};
  const std::string base = "/api/v1/houses/" + o.house_id;
  const int slots = o.days * 96;
  std::mt19937_64 storm(o.seed * 7919 + 17);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  bool last_on = false, seen_command = false;
  int64_t run_start_s = 0, mid_hour_switch_hour_s = -1;
  bool run_is_first = true;  // the run before the first switch has no known start
  for (int k = 0; k < slots; ++k) {
    if (o.stop != nullptr && o.stop->load()) break;
    const auto slot_wall_start = std::chrono::steady_clock::now();
    const int64_t t = o.start_time_s + int64_t{k} * 900;
    if (t % 3600 == 0 || k == 0) {
      const ForecastBodies f = ForecastBodiesFor(forecaster.At(t), t);
      if ((f.has_weather() && !Send(client, "PUT", base + "/forecasts/weather", f.weather, headers,
                                    nullptr, &result.error)) ||
          (f.has_prices() && !Send(client, "PUT", base + "/forecasts/prices", f.prices, headers,
                                   nullptr, &result.error))) {
        return result;
      }
    }
    const WeatherPoint now = WeatherAt(scenario.weather, t);
    Measurement m = plant->Measure(now.outdoor_temperature_k, now.solar_irradiance_w_m2);
    m.time_s = t;
    json answer;
    if (!Send(client, "POST", base + "/measurements", SampleJson(m, house), headers, &answer,
              &result.error)) {
      return result;
    }
    result.control_steps += answer.value("control_steps_run", 0);
    auto res = client.Get(base + "/setpoints", headers);
    if (!res || res->status != 200) {
      result.error = "GET setpoints failed";
      return result;
    }
    const json sp = json::parse(res->body, nullptr, false);
    ++result.sources[sp.value("source", std::string("?"))];
    const bool on = sp.value("heat_pump_on", false);
    if (seen_command && on != last_on) {
      ++result.heat_pump_switches;
      if (t % 3600 != 0) {
        ++result.mid_hour_switches;
        mid_hour_switch_hour_s = t - t % 3600;
      }
      if (!run_is_first) {
        int64_t& shortest = last_on ? result.shortest_on_run_s : result.shortest_off_run_s;
        const int64_t run_s = t - run_start_s;
        if (shortest < 0 || run_s < shortest) shortest = run_s;
      }
      run_is_first = false;
      run_start_s = t;
    }
    if (!seen_command) run_start_s = t;
    seen_command = true;
    last_on = on;
    const Setpoints setpoints = PlantSetpointsFromServed(sp, house, t);
    for (int s = 0; s < 15; ++s) {
      const WeatherPoint w = WeatherAt(scenario.weather, plant->time_s());
      const PlantStepResult step =
          plant->Step(setpoints, {w.outdoor_temperature_k, w.solar_irradiance_w_m2, std::nullopt});
      result.plant_restart_refusals += step.restart_refused ? 1 : 0;
    }
    if (o.reference_change_probability > 0.0 && uniform(storm) < o.reference_change_probability) {
      json rooms = json::object();
      const int count = 1 + static_cast<int>(uniform(storm) * 3.0);
      for (int c = 0; c < count; ++c) {
        const size_t i = static_cast<size_t>(uniform(storm) * house.rooms.size());
        const double reference_c = 19.0 + 0.5 * std::floor(uniform(storm) * 9.0);  // 19..23
        rooms[house.rooms[std::min(i, house.rooms.size() - 1)].id] = reference_c;
      }
      if (!Send(client, "PUT", base + "/references", {{"rooms", rooms}}, headers, nullptr,
                &result.error)) {
        return result;
      }
      ++result.reference_changes;
      // The next sample replans; it lies in the hour of a mid-hour switch when the change
      // comes before that hour ends (the sequence that once aborted the server).
      const int64_t next_s = t + 900;
      if (mid_hour_switch_hour_s == next_s - next_s % 3600) ++result.changes_after_mid_hour_switch;
    }
    ++result.slots;
    if (o.verbose && t % 3600 == 0) {
      std::fprintf(stderr, "demo %s %s: source %s, supply %.1f C, mean room %.2f C\n",
                   o.house_id.c_str(), FormatTime(t).c_str(),
                   sp.value("source", std::string("?")).c_str(),
                   sp.value("supply_temperature_c", 0.0),
                   CelsiusFromKelvin(plant->room_temperatures_k().mean()));
    }
    if (o.wall_s_per_slot > 0.0) {
      std::this_thread::sleep_until(slot_wall_start +
                                    std::chrono::duration<double>(o.wall_s_per_slot));
    }
  }
  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

Setpoints PlantSetpointsFromServed(const json& body, const HouseConfig& house, int64_t time_s) {
  Setpoints setpoints;
  setpoints.time_s = time_s;
  setpoints.valid_until_s = time_s + 900;
  setpoints.heat_pump_on = body.value("heat_pump_on", false);
  setpoints.supply_temperature_k = KelvinFromCelsius(body.value("supply_temperature_c", 20.0));
  const json no_valves = json::object();
  const json& valves = body.contains("valves_open") ? body["valves_open"] : no_valves;
  for (const RoomConfig& room : house.rooms)
    setpoints.valves_open.push_back(valves.value(room.id, false));
  return setpoints;
}

}  // namespace heatmpc::cli
