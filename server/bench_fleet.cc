// heatmpc bench fleet: N houses against one running server, the way home automation drives
// them (docs/scaling.md). Every house is created through the API (the default house
// file; each house's plant is perturbed by its own seed), then for each 15-minute slot of
// house time every house, at a random moment inside the slot's window of real time, puts
// its forecasts (at full hours), posts the plant's measurement (which runs the control
// step) and reads its setpoints, which drive its plant (core/sim/plant.h) for the next 15
// minutes; a few dashboard users refresh the dashboard's pages meanwhile. Real HTTP, one
// keep-alive connection per client thread.
//
// Time: a slot of house time lasts --slot-s of real time (900 s: real time). A step is late
// when its measurements post has not answered by the end of its slot's window, i.e. before
// the next slot's samples are due. The server must run with --replay (the house clock is
// 2021). Prints one JSON object; the exit status is 1 when a house failed.
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/io/house_file.h"
#include "core/scenario/synthetic_winter.h"
#include "core/sim/forecaster.h"
#include "core/sim/plant.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"
#include "server/forecast_bodies.h"
#include "server/plant_driver.h"
#include "service/wire_output.h"

// Last: <resolv.h> (pulled in by httplib) defines _res, which Eigen uses as a name.
#include <httplib.h>

namespace heatmpc::cli {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct FleetOptions {
  int port = 8080;
  std::string token;
  long long houses = 100;
  double slot_s = 900.0;
  int slots = 4;
  int clients = 16;
  int dashboards = 2;
  double dashboard_period_s = 10.0;
  double spread = 0.8;  // share of the slot window the houses' posts are spread over
  // A quarter before the hour: the first slot initialises the houses, the second is an
  // hourly one (flex and comfort MPC) in steady state.
  std::string start = "2021-01-03T23:45:00Z";
  long long server_pid = 0;
  bool skip_create = false;
};

// What the kernel says about the server process (0 when unknown).
struct ProcessSample {
  double rss_mib = 0.0;
  double cpu_s = 0.0;  // user + system
};

ProcessSample SampleProcess(long long pid) {
  ProcessSample s;
  if (pid <= 0) return s;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_mib = std::atof(line.c_str() + 6) / 1024.0;
  }
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  // Fields after the command name (which may hold spaces) : state is field 3, utime 14.
  const size_t close = text.rfind(')');
  if (close != std::string::npos) {
    std::istringstream rest(text.substr(close + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
      if (i == 14) utime = std::atof(field.c_str());
      if (i == 15) stime = std::atof(field.c_str());
    }
    s.cpu_s = (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
  }
  return s;
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// Latencies of one kind of request, ms, collected from every thread.
class Latencies {
 public:
  void Add(double ms) {
    std::lock_guard<std::mutex> lock(mutex_);
    values_.push_back(ms);
  }
  json Summary() const {
    std::lock_guard<std::mutex> lock(mutex_);
    const TimingSummary s = Summarise(values_);
    return {{"count", values_.size()}, {"p50_ms", s.median}, {"p99_ms", s.p99}, {"max_ms", s.max}};
  }

 private:
  mutable std::mutex mutex_;
  std::vector<double> values_;
};

struct Counters {
  std::atomic<long long> steps{0}, late_steps{0}, unstepped{0}, overloaded{0}, errors{0};
  std::mutex mutex;
  std::string first_error;
  void Error(const std::string& what) {
    ++errors;
    std::lock_guard<std::mutex> lock(mutex);
    if (first_error.empty()) first_error = what;
  }
};

// One house as its home automation sees it.
struct FleetHouse {
  std::string id;
  std::unique_ptr<Plant> plant;
  std::mutex mutex;  // one slot at a time (a late slot delays the next, as it would)
};

// The forecasts of one full hour, the same for every house (one region's weather and spot
// price), as request bodies.
struct HourForecasts {
  std::string weather, prices;
};

HourForecasts HourForecastBodies(Forecaster* forecaster, int64_t t) {
  const ForecastBodies f = ForecastBodiesFor(forecaster->At(t), t);
  return {f.weather.dump(), f.prices.dump()};
}

std::unique_ptr<httplib::Client> Connect(int port) {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port);
  client->set_keep_alive(true);
  client->set_tcp_nodelay(true);
  client->set_read_timeout(120, 0);
  client->set_connection_timeout(30, 0);
  return client;
}

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

int RunBenchFleet(const FleetOptions& o) {
  HouseConfig house;
  if (!LoadHouseForCommand("bench fleet", DefaultHouseFile(), &house)) return 1;
  const std::optional<int64_t> start_s = ParseTime(o.start);
  if (!start_s || *start_s % 900 != 0) {
    std::fprintf(stderr, "heatmpc bench fleet: --start must be a slot start (RFC 3339)\n");
    return 2;
  }
  const httplib::Headers headers = {{"Authorization", "Bearer " + o.token}};
  json report = {{"houses", o.houses},
                 {"slots", o.slots},
                 {"slot_s", o.slot_s},
                 {"time_compression", 900.0 / o.slot_s},
                 {"clients", o.clients},
                 {"dashboard_users", o.dashboards},
                 {"load_average_at_start", LoadAverage()}};

  // 1. The houses, through the API.
  std::vector<std::unique_ptr<FleetHouse>> fleet;
  for (long long i = 0; i < o.houses; ++i) {
    fleet.push_back(std::make_unique<FleetHouse>());
    fleet.back()->id = "fleet-" + std::to_string(i);
  }
  const ProcessSample before_create = SampleProcess(o.server_pid);
  const auto create_start = Clock::now();
  Counters counters;
  {
    std::atomic<long long> next{0};
    std::vector<std::thread> threads;
    for (int c = 0; c < o.clients; ++c) {
      threads.emplace_back([&] {
        auto client = Connect(o.port);
        for (long long i; (i = next++) < o.houses;) {
          if (o.skip_create) break;
          HouseConfig h = house;
          h.id = fleet[static_cast<size_t>(i)]->id;
          auto res = client->Post("/api/v1/houses", headers, HouseToJson(h), "application/json");
          if (!res || (res->status != 201 && res->status != 409)) {
            counters.Error("creating " + h.id + ": " +
                           (res ? std::to_string(res->status) + " " + res->body
                                : httplib::to_string(res.error())));
          }
        }
      });
    }
    for (std::thread& t : threads) t.join();
  }
  const double create_s = std::chrono::duration<double>(Clock::now() - create_start).count();
  const ProcessSample after_create = SampleProcess(o.server_pid);
  report["create_houses_s"] = create_s;
  if (o.server_pid > 0) {
    report["server_rss_mib_before_houses"] = before_create.rss_mib;
    report["server_rss_mib_after_houses"] = after_create.rss_mib;
    report["server_rss_kib_per_house"] =
        1024.0 * (after_create.rss_mib - before_create.rss_mib) / static_cast<double>(o.houses);
  }
  if (counters.errors > 0) {
    report["first_error"] = counters.first_error;
    std::printf("%s\n", report.dump(2).c_str());
    return 1;
  }

  // 2. The plants (one scenario and one forecaster for the region; each plant perturbed by
  // its house's seed) and the forecasts of every full hour driven.
  SyntheticWinterOptions winter;
  winter.seed = 1;
  winter.start_time_s = *start_s - *start_s % 86400;
  winter.days = (*start_s - winter.start_time_s + int64_t{o.slots} * 900) / 86400 + 2;
  const Scenario scenario = GenerateSyntheticWinter(winter);
  const WeatherPoint w0 = WeatherAt(scenario.weather, *start_s);
  const int plant_days = static_cast<int>((int64_t{o.slots} * 900) / 86400 + 1);
  for (long long i = 0; i < o.houses; ++i) {
    PlantOptions plant_options;
    plant_options.seed = static_cast<uint64_t>(i + 1);
    auto plant = Plant::Create(house, plant_options, *start_s, plant_days);
    if (!plant.ok()) {
      std::fprintf(stderr, "heatmpc bench fleet: %s\n", plant.status().message().c_str());
      return 1;
    }
    plant->InitialiseSteadyState(
        std::vector<double>(house.rooms.size(),
                            KelvinFromCelsius(house.comfort.default_reference_c)),
        w0.outdoor_temperature_k);
    fleet[static_cast<size_t>(i)]->plant = std::make_unique<Plant>(std::move(*plant));
  }
  ForecastOptions forecast_options;
  Forecaster forecaster(scenario, house.solar, forecast_options);
  std::map<int64_t, HourForecasts> forecasts;
  for (int k = 0; k < o.slots; ++k) {
    const int64_t t = *start_s + int64_t{k} * 900;
    if (t % 3600 == 0 || k == 0) forecasts[t] = HourForecastBodies(&forecaster, t);
  }

  // 3. The schedule: every house once per slot, at a random moment in the first `spread`
  // of the slot's window.
  struct Task {
    double due_s;  // real time after the drive's start
    int slot;
    size_t house;
  };
  std::vector<Task> tasks;
  std::mt19937_64 random(12345);
  std::uniform_real_distribution<double> offset(0.0, o.spread * o.slot_s);
  for (int k = 0; k < o.slots; ++k) {
    for (size_t i = 0; i < fleet.size(); ++i)
      tasks.push_back({k * o.slot_s + offset(random), k, i});
  }
  std::sort(tasks.begin(), tasks.end(),
            [](const Task& a, const Task& b) { return a.due_s < b.due_s; });

  Latencies setpoints_ms, measurements_ms, forecasts_ms, dashboard_ms;
  const ProcessSample before_drive = SampleProcess(o.server_pid);
  const auto drive_start = Clock::now() + std::chrono::milliseconds(200);
  std::atomic<size_t> next_task{0};
  std::atomic<bool> drive_done{false};
  // The server's CPU time at every slot boundary: the CPU each slot's steps cost (the posts
  // of a slot that is not late are answered before its window ends).
  std::vector<ProcessSample> at_slot_end(static_cast<size_t>(o.slots));
  std::vector<std::atomic<long long>> steps_in_slot(static_cast<size_t>(o.slots));
  std::vector<std::atomic<long long>> late_in_slot(static_cast<size_t>(o.slots));
  std::thread monitor([&] {
    for (int k = 0; k < o.slots; ++k) {
      std::this_thread::sleep_until(drive_start +
                                    std::chrono::duration<double>((k + 1) * o.slot_s));
      at_slot_end[static_cast<size_t>(k)] = SampleProcess(o.server_pid);
    }
  });
  std::vector<std::thread> threads;
  for (int c = 0; c < o.clients; ++c) {
    threads.emplace_back([&] {
      auto client = Connect(o.port);
      for (size_t n; (n = next_task++) < tasks.size();) {
        const Task& task = tasks[n];
        std::this_thread::sleep_until(drive_start + std::chrono::duration<double>(task.due_s));
        FleetHouse& h = *fleet[task.house];
        std::lock_guard<std::mutex> lock(h.mutex);
        const std::string base = "/api/v1/houses/" + h.id;
        const int64_t t = *start_s + int64_t{task.slot} * 900;
        if (auto f = forecasts.find(t); f != forecasts.end()) {
          for (const auto& [kind, body] :
               {std::pair{"weather", &f->second.weather}, std::pair{"prices", &f->second.prices}}) {
            const auto start = Clock::now();
            auto res = client->Put(base + "/forecasts/" + kind, headers, *body, "application/json");
            forecasts_ms.Add(MsSince(start));
            if (!res || res->status != 200) {
              if (res && res->status == 503) ++counters.overloaded;
              counters.Error("PUT " + base + "/forecasts/" + kind + ": " +
                             (res ? std::to_string(res->status) : httplib::to_string(res.error())));
            }
          }
        }
        const WeatherPoint now = WeatherAt(scenario.weather, t);
        Measurement m = h.plant->Measure(now.outdoor_temperature_k, now.solar_irradiance_w_m2);
        m.time_s = t;
        if (m.solar_irradiance_w_m2) {
          m.solar_irradiance_w_m2 = std::max(0.0, *m.solar_irradiance_w_m2);
        }
        const std::string sample = service::MeasurementToJson(m, house).dump();
        auto start = Clock::now();
        auto res = client->Post(base + "/measurements", headers, sample, "application/json");
        measurements_ms.Add(MsSince(start));
        const double slot_end_s = (task.slot + 1) * o.slot_s;
        if (std::chrono::duration<double>(Clock::now() - drive_start).count() > slot_end_s) {
          ++counters.late_steps;
          ++late_in_slot[static_cast<size_t>(task.slot)];
        }
        if (!res || res->status != 200) {
          if (res && res->status == 503) {
            ++counters.overloaded;
          } else {
            counters.Error("POST " + base + "/measurements: " +
                           (res ? std::to_string(res->status) + " " + res->body
                                : httplib::to_string(res.error())));
          }
          continue;
        }
        const json answer = json::parse(res->body, nullptr, false);
        if (answer.is_object() && answer.value("control_steps_run", 0) == 1) {
          ++counters.steps;
          ++steps_in_slot[static_cast<size_t>(task.slot)];
        } else {
          ++counters.unstepped;
        }
        start = Clock::now();
        auto sp_res = client->Get(base + "/setpoints", headers);
        setpoints_ms.Add(MsSince(start));
        if (!sp_res || sp_res->status != 200) {
          counters.Error(
              "GET " + base + "/setpoints: " +
              (sp_res ? std::to_string(sp_res->status) : httplib::to_string(sp_res.error())));
          continue;
        }
        const json sp = json::parse(sp_res->body, nullptr, false);
        if (!sp.is_object()) continue;
        const Setpoints setpoints = PlantSetpointsFromServed(sp, house, t);
        for (int s = 0; s < 15; ++s) {
          const WeatherPoint w = WeatherAt(scenario.weather, h.plant->time_s());
          h.plant->Step(setpoints,
                        {w.outdoor_temperature_k, w.solar_irradiance_w_m2, std::nullopt});
        }
      }
    });
  }
  // The dashboard users: each refreshes one house's pages as web-static/ does.
  for (int d = 0; d < o.dashboards; ++d) {
    threads.emplace_back([&, d] {
      auto client = Connect(o.port);
      std::mt19937_64 pick(static_cast<uint64_t>(d) + 99);
      while (!drive_done) {
        const auto refresh = Clock::now();
        const std::string base = "/api/v1/houses/" + fleet[pick() % fleet.size()]->id;
        const double elapsed_s = std::chrono::duration<double>(Clock::now() - drive_start).count();
        const int64_t house_now_s =
            *start_s + static_cast<int64_t>(std::max(0.0, elapsed_s) / o.slot_s * 900.0);
        const std::string window =
            "from=" + FormatTime(house_now_s - 86400) + "&to=" + FormatTime(house_now_s + 900);
        const std::vector<std::string> pages = {
            "/api/v1/houses",
            base,
            base + "/setpoints",
            base + "/budget",
            base + "/state",
            base + "/references",
            base + "/schedule",
            base + "/history/series",
            base +
                "/history?series=room_temperature_c.0.1,room_temperature_c.1.1,"
                "setpoint_supply_temperature_c,supply_temperature_c,return_temperature_c,"
                "heat_pump_electric_power_w&" +
                window,
            base + "/kpis?" + window};
        for (const std::string& page : pages) {
          const auto start = Clock::now();
          auto res = client->Get(page, headers);
          dashboard_ms.Add(MsSince(start));
          if (!res || res->status != 200) {
            counters.Error("GET " + page + ": " +
                           (res ? std::to_string(res->status) + " " + res->body.substr(0, 200)
                                : httplib::to_string(res.error())));
          }
        }
        const auto until = refresh + std::chrono::duration<double>(o.dashboard_period_s);
        while (!drive_done && Clock::now() < until) {
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
      }
    });
  }
  for (int c = 0; c < o.clients; ++c) threads[static_cast<size_t>(c)].join();
  drive_done = true;
  for (size_t c = static_cast<size_t>(o.clients); c < threads.size(); ++c) threads[c].join();
  monitor.join();
  const double drive_s = std::chrono::duration<double>(Clock::now() - drive_start).count();
  const ProcessSample after_drive = SampleProcess(o.server_pid);

  // 4. CPU per step, from the server's own thread-CPU counters.
  json step_cpu = json::object();
  {
    auto client = Connect(o.port);
    auto res = client->Get("/metrics", headers);
    if (res && res->status == 200) {
      std::istringstream lines(res->body);
      std::map<std::string, double> sums, counts;
      for (std::string line; std::getline(lines, line);) {
        for (const char* layer : {"comfort", "hourly"}) {
          const std::string label = std::string("{layer=\"") + layer + "\"} ";
          for (const char* part : {"sum", "count"}) {
            const std::string key = std::string("heatmpc_control_step_cpu_seconds_") + part + label;
            if (line.rfind(key, 0) == 0) {
              (std::string(part) == "sum" ? sums : counts)[layer] =
                  std::atof(line.c_str() + key.size());
            }
          }
        }
      }
      for (const char* layer : {"comfort", "hourly"}) {
        if (counts[layer] > 0) {
          step_cpu[std::string(layer) + "_steps"] = counts[layer];
          step_cpu[std::string(layer) + "_cpu_ms_mean"] = 1000.0 * sums[layer] / counts[layer];
        }
      }
    }
  }
  const long long steps = counters.steps.load();
  report["drive_s"] = drive_s;
  report["control_steps"] = steps;
  report["late_steps"] = counters.late_steps.load();
  report["posts_that_did_not_step"] = counters.unstepped.load();
  report["overloaded_503"] = counters.overloaded.load();
  report["errors"] = counters.errors.load();
  if (!counters.first_error.empty()) report["first_error"] = counters.first_error;
  report["get_setpoints"] = setpoints_ms.Summary();
  report["post_measurements"] = measurements_ms.Summary();
  report["put_forecasts"] = forecasts_ms.Summary();
  report["dashboard_gets"] = dashboard_ms.Summary();
  report["step_cpu_on_worker"] = step_cpu;
  if (o.server_pid > 0 && steps > 0) {
    const double cpu_s = after_drive.cpu_s - before_drive.cpu_s;
    report["server_cpu_s_during_drive"] = cpu_s;
    // Everything the server did (HTTP, JSON, SQLite, solvers, dashboards) per step.
    report["server_cpu_ms_per_step"] = 1000.0 * cpu_s / static_cast<double>(steps);
    json slots = json::array();
    double worst_ms = 0.0;
    for (int k = 0; k < o.slots; ++k) {
      const size_t i = static_cast<size_t>(k);
      const double slot_cpu_s =
          at_slot_end[i].cpu_s - (k == 0 ? before_drive : at_slot_end[i - 1]).cpu_s;
      const long long n = steps_in_slot[i].load();
      const int64_t t = *start_s + int64_t{k} * 900;
      const double ms = n > 0 ? 1000.0 * slot_cpu_s / static_cast<double>(n) : 0.0;
      // The first slot initialises every house (no state yet): not a steady slot.
      if (k > 0) worst_ms = std::max(worst_ms, ms);
      slots.push_back({{"house_time", FormatTime(t)},
                       {"hourly", t % 3600 == 0},
                       {"steps", n},
                       {"late_steps", late_in_slot[i].load()},
                       {"server_cpu_s", slot_cpu_s},
                       {"server_cpu_ms_per_step", ms}});
    }
    report["per_slot"] = slots;
    if (worst_ms > 0.0) {
      // In real time every house steps once per 900 s slot, and every house's hourly step
      // falls in the same slot: the worst slot's CPU per step bounds what 2 cores carry.
      report["worst_slot_server_cpu_ms_per_step"] = worst_ms;
      report["houses_2_cores_carry_in_real_time_at_full_cpu"] = 2.0 * 900.0 * 1000.0 / worst_ms;
    }
    report["server_rss_mib_after_drive"] = after_drive.rss_mib;
  }
  report["load_average_at_end"] = LoadAverage();
  std::printf("%s\n", report.dump(2).c_str());
  return counters.errors == 0 ? 0 : 1;
}

}  // namespace

void AddBenchFleet(CLI::App* bench, CommandRun* run) {
  auto o = std::make_shared<FleetOptions>();
  CLI::App* c = bench->add_subcommand(
      "fleet",
      "N houses (fleet-0..N-1, created through the API) on a server at 127.0.0.1:PORT started "
      "with --replay, each posting its plant's measurement, reading setpoints once per slot "
      "and putting forecasts hourly, plus dashboard users (docs/scaling.md)");
  c->add_option("--port", o->port, "the server's port")->check(CLI::Range(1, 65535))->required();
  c->add_option("--token", o->token, "write token")->required();
  c->add_option("--houses", o->houses, "houses")
      ->check(CLI::Range(1LL, 1000000LL))
      ->capture_default_str();
  c->add_option("--slots", o->slots, "15-minute slots of house time to drive")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  c->add_option("--slot-s", o->slot_s, "real seconds per slot (900: real time)")
      ->check(CLI::Range(0.1, 900.0))
      ->capture_default_str();
  c->add_option("--clients", o->clients, "client threads, one keep-alive connection each")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  c->add_option("--dashboards", o->dashboards, "dashboard users")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  c->add_option("--dashboard-period-s", o->dashboard_period_s, "seconds between refreshes")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  c->add_option("--spread", o->spread, "share of each slot the posts are spread over")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  c->add_option("--start", o->start, "house time of the first slot (a slot start)")
      ->capture_default_str();
  c->add_option("--server-pid", o->server_pid,
                "the server's pid, for its memory and CPU from /proc (0: not reported)")
      ->check(CLI::Range(0LL, 1LL << 40));
  c->add_flag("--skip-create", o->skip_create, "the houses exist already");
  c->callback([o, run] { *run = [o] { return RunBenchFleet(*o); }; });
}

}  // namespace heatmpc::cli
