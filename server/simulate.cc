// heatmpc simulate: closed-loop runs of a controller against the plant simulator through a
// scenario, with KPIs as JSON, the time series as CSV and charts drawn by gnuplot.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/io/scenario_files.h"
#include "core/sim/closed_loop.h"
#include "core/sim/controller_factory.h"
#include "server/args.h"
#include "server/bench.h"
#include "server/commands.h"
#include "server/resources.h"
#include "service/wire_output.h"

namespace heatmpc::cli {
namespace {

constexpr const char* kCommand = "simulate";

void PrintSimulateHelp() {
  std::printf(
      "usage: heatmpc simulate [--controller rbc|mpc | --compare] [--scenario NAME]\n"
      "                        [--days N] [--seed S] [--house FILE] [--data-dir DIR]\n"
      "                        [--json FILE] [--csv FILE] [--plot DIR] [--progress]\n"
      "                        [--perturbation F] [--band K] [--perfect-forecasts]\n\n"
      "Runs a controller in closed loop on the plant simulator (docs/simulation.md).\n"
      "  --controller NAME  controller to run (default rbc); registered:");
  for (const ControllerEntry& e : RegisteredControllers()) std::printf(" %s", e.name);
  std::printf(
      "\n  --compare          run rbc and mpc on the same plant, weather, prices and seeds\n"
      "  --scenario NAME    synthetic (default), thesis (28 days from 1 Jan, 20 C then 22 C\n"
      "                     after 14 days), dtu-2021-01, dtu-2024-12 (DTU Lyngby weather + DK2\n"
      "                     prices)\n"
      "  --days N           simulated days (default: the scenario's length)\n"
      "  --seed S           plant perturbation, sensor noise, gains, forecast errors and\n"
      "                     synthetic weather (default 1)\n"
      "  --data-dir DIR     scenario data folder (default <share>/data; ../shared/data\n"
      "                     has the same layout)\n"
      "  --json FILE        KPIs as JSON, an object keyed by controller name\n"
      "  --csv FILE         15-minute time series (with --compare: FILE per controller,\n"
      "                     the name inserted before the extension)\n"
      "  --plot DIR         PNG charts via gnuplot, and the script and data used\n"
      "  --progress         progress on stderr (default only when stderr is a terminal)\n"
      "  --perturbation F   plant parameter perturbation factor (default 0.1)\n"
      "  --band K           comfort band half-width for discomfort, K (default 1.0)\n"
      "  --perfect-forecasts  forecasts equal to the truth (the thesis's setting)\n"
      "\n       heatmpc simulate --via-http http://HOST:PORT [--token T] [--house-id ID]\n"
      "                        [--house FILE] [--days N] [--seed S] [--reference-storm P]\n"
      "Drives house ID (default 'default') of a running server from the plant simulator:\n"
      "measurements posted every 15 minutes, forecasts every hour, setpoints read back and\n"
      "applied. The token defaults to $HEATMPC_TOKEN; --house is the plant's nominal house.\n"
      "--reference-storm P: after each slot, with probability P, 1-3 rooms get a new\n"
      "reference in [19, 23] C (an automation nudging rooms). Prints slots, control steps,\n"
      "heat-pump switches and runs and setpoint sources as JSON; KPIs come from GET .../kpis.\n");
}

std::string WithSuffix(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + "-" + suffix + p.extension().string())).string();
}

bool WriteCsv(const std::string& path, const HouseConfig& house, const ClosedLoopResult& r) {
  std::ofstream out(path);
  if (!out) return false;
  out << "time,day,outdoor_c,irradiance_w_m2,price_dkk_per_kwh,heat_pump_on,compressor_on_fraction,"
         "supply_c,supply_command_c,heat_w,planned_heat_w,electric_w,pv_w,grid_w,valves_open,"
         "mean_room_c,mean_reference_c,source";
  for (const RoomConfig& room : house.rooms) out << ",room_" << room.id << "_c";
  for (const RoomConfig& room : house.rooms) out << ",reference_" << room.id << "_c";
  for (const RoomConfig& room : house.rooms) out << ",valve_" << room.id;
  out << "\n";
  const double total_area = house.TotalFloorAreaM2();
  const int64_t start = r.rows.empty() ? 0 : r.rows.front().time_s;
  char line[512];
  for (const TimeSeriesRow& row : r.rows) {
    int open = 0;
    double mean_room = 0.0, mean_ref = 0.0;
    for (size_t i = 0; i < house.rooms.size(); ++i) {
      open += row.valves_open[i] ? 1 : 0;
      mean_room += house.rooms[i].floor_area_m2 / total_area * row.room_temperature_k[i];
      mean_ref += house.rooms[i].floor_area_m2 / total_area * row.reference_k[i];
    }
    std::snprintf(line, sizeof(line),
                  "%s,%.5f,%.3f,%.2f,%.5f,%d,%.3f,%.3f,%.3f,%.1f,%s,%.1f,%.1f,%.1f,%d,%.3f,%.3f,%s",
                  FormatTime(row.time_s).c_str(), static_cast<double>(row.time_s - start) / 86400.0,
                  CelsiusFromKelvin(row.outdoor_temperature_k), row.solar_irradiance_w_m2,
                  row.price_dkk_per_kwh, row.heat_pump_on ? 1 : 0, row.compressor_on_fraction,
                  CelsiusFromKelvin(row.supply_temperature_k),
                  CelsiusFromKelvin(row.supply_command_k), row.heat_w,
                  std::isnan(row.planned_heat_w) ? "" : std::to_string(row.planned_heat_w).c_str(),
                  row.electric_w, row.pv_w, row.grid_w, open, CelsiusFromKelvin(mean_room),
                  CelsiusFromKelvin(mean_ref), row.source.c_str());
    out << line;
    for (double t : row.room_temperature_k) out << "," << CelsiusFromKelvin(t);
    for (double t : row.reference_k) out << "," << CelsiusFromKelvin(t);
    for (bool v : row.valves_open) out << "," << (v ? 1 : 0);
    out << "\n";
  }
  return static_cast<bool>(out);
}

// One controller's KPIs (the service's KPI JSON, service::KpisJson) and what only a
// simulation knows.
nlohmann::json KpiJson(const ClosedLoopResult& r, const HouseConfig& house) {
  const Kpis& k = r.kpis;
  nlohmann::json j = service::KpisJson(k, house);
  j["commanded_starts"] = k.commanded_starts;
  j["refused_restarts"] = k.refused_restarts;
  j["step_ms_median"] = k.step_ms_median;
  j["step_ms_p99"] = k.step_ms_p99;
  j["step_ms_max"] = k.step_ms_max;
  j["valve_configurations"] = r.valve_configurations;
  j["wall_s"] = r.wall_s;
  return j;
}

// Writes DIR/<name>.gp and runs gnuplot on it; the charts are PNGs beside it.
bool Plot(const std::string& dir, const std::string& csv, const HouseConfig& house,
          const std::string& name, const std::string& title) {
  const int n = static_cast<int>(house.rooms.size());
  const int first_room_col = 19, first_ref_col = 19 + n;
  const std::string script_path = dir + "/" + name + ".gp";
  std::ofstream gp(script_path);
  if (!gp) return false;
  auto png = [&](const std::string& chart, int height) {
    gp << "set output '" << dir << "/" << name << "-" << chart << ".png'\n"
       << "set terminal pngcairo size 1400," << height << " font 'Sans,10'\n";
  };
  gp << "# Generated by heatmpc simulate; run 'gnuplot " << name << ".gp' to redraw.\n"
     << "set datafile separator ','\nset key outside right top\nset grid\n"
     << "set xlabel 'day'\ndata = '" << csv << "'\n";
  png("rooms", 900);
  gp << "set multiplot layout 2,1 title '" << title << ": room temperatures vs references'\n";
  for (int floor = 0; floor <= 1; ++floor) {
    gp << "set title '" << (floor == 0 ? "ground floor" : "first floor") << "'\n"
       << "set ylabel 'C'\nplot ";
    bool first = true;
    for (int i = 0; i < n; ++i) {
      if ((house.rooms[i].floor == 0) != (floor == 0)) continue;
      gp << (first ? "" : ", ") << "data using 2:" << first_room_col + i
         << " with lines lw 1 title 'room " << house.rooms[i].id << "'";
      first = false;
    }
    for (int i = 0; i < n; ++i) {
      if ((house.rooms[i].floor == 0) != (floor == 0)) continue;
      gp << ", data using 2:" << first_ref_col + i << " with lines lw 2 dt 2 lc 'black' title "
         << (i == 0 || i == 7 ? "'reference'" : "''");
      break;
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  png("supply", 500);
  gp << "set title '" << title << ": supply temperature'\nset ylabel 'C'\n"
     << "plot data using 2:8 with lines title 'supply (delivered)', "
        "data using 2:9 with lines dt 2 title 'supply (commanded)', "
        "data using 2:3 with lines title 'outdoor'\n";
  png("valves", 500);
  gp << "set title '" << title << ": open valves and heat-pump state'\nset ylabel 'count'\n"
     << "set y2label 'fraction'\nset y2tics\nset y2range [0:1.05]\n"
     << "plot data using 2:15 with steps title 'open valves', "
        "data using 2:7 axes x1y2 with lines title 'compressor on (fraction)', "
        "data using 2:6 axes x1y2 with steps dt 2 title 'heat pump commanded on'\n"
     << "unset y2label\nunset y2tics\nset autoscale y2\n";
  png("heat", 500);
  gp << "set title '" << title << ": planned vs delivered heat'\nset ylabel 'W'\n"
     << "plot data using 2:10 with lines title 'delivered heat', "
        "data using 2:11 with lines title 'planned heat (controller)'\n";
  png("price-grid", 500);
  gp << "set title '" << title << ": price and grid power'\nset ylabel 'W'\n"
     << "set y2label 'DKK/kWh'\nset y2tics\n"
     << "plot data using 2:14 with lines title 'grid import', "
        "data using 2:13 with lines title 'PV', "
        "data using 2:5 axes x1y2 with steps title 'spot price'\n";
  gp.close();
  const std::string command = "gnuplot '" + script_path + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return false;
  char buffer[256];
  std::string output;
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  if (status != 0) {
    std::fprintf(stderr,
                 "heatmpc simulate: gnuplot failed (is gnuplot installed? see "
                 "scripts/install-deps.sh):\n%s",
                 output.c_str());
    return false;
  }
  return true;
}

}  // namespace

int RunSimulate(int argc, char** argv, int first) {
  Args args(argc, argv, first, {"help", "compare", "progress", "perfect-forecasts"});
  if (args.Has("help")) {
    PrintSimulateHelp();
    return 0;
  }
  std::string error;
  long long days = 0, seed = 1;
  double perturbation = 0.1, band_k = 1.0, reference_storm = 0.0;
  if (!args.GetInt("days", 0, &days, &error) || !args.GetInt("seed", 1, &seed, &error) ||
      !args.GetDouble("perturbation", 0.1, &perturbation, &error) ||
      !args.GetDouble("band", 1.0, &band_k, &error) ||
      !args.GetDouble("reference-storm", 0.0, &reference_storm, &error)) {
    return UsageError(kCommand, error);
  }
  const bool compare = args.Has("compare");
  const std::string controller_name = args.Get("controller").value_or("rbc");
  const std::string scenario_name = args.Get("scenario").value_or("synthetic");
  const std::string house_path = args.Get("house").value_or(DefaultHouseFile());
  const std::string data_dir = args.Get("data-dir").value_or(ScenarioDataDir());
  const std::optional<std::string> json_path = args.Get("json"), csv_path = args.Get("csv"),
                                   plot_dir = args.Get("plot");
  const bool progress = args.Has("progress") || isatty(STDERR_FILENO);
  const bool perfect = args.Has("perfect-forecasts");
  const std::optional<std::string> via_http = args.Get("via-http");
  const char* token_env = std::getenv("HEATMPC_TOKEN");
  const std::string token = args.Get("token").value_or(token_env ? token_env : "");
  const std::string house_id = args.Get("house-id").value_or("default");
  if (!args.parse_error().empty()) return UsageError(kCommand, args.parse_error());
  if (auto unused = args.Unused(); !unused.empty()) {
    return UsageError(kCommand, "unknown option " + unused.front());
  }
  if (!args.positional().empty()) return UsageError(kCommand, "unexpected " + args.positional()[0]);
  if (days < 0 || days > 60) return UsageError(kCommand, "--days must be 1..60");
  if (seed < 0) return UsageError(kCommand, "--seed must be >= 0");
  if (compare && args.Get("controller")) {
    return UsageError(kCommand, "--compare runs rbc and mpc; do not also give --controller");
  }

  HouseConfig house;
  if (!LoadHouseForCommand(kCommand, house_path, &house)) return 1;
  if (via_http) {
    if (!(reference_storm >= 0.0 && reference_storm <= 1.0)) {
      return UsageError(kCommand, "--reference-storm must be a probability in [0, 1]");
    }
    return SimulateViaHttp(*via_http, token, house_id, house,
                           days == 0 ? 1 : static_cast<int>(days), static_cast<uint64_t>(seed),
                           reference_storm);
  }

  // Build every controller first, so a missing one fails before any simulation runs.
  const std::vector<std::string> names =
      compare ? std::vector<std::string>{"rbc", "mpc"} : std::vector<std::string>{controller_name};
  std::vector<std::unique_ptr<Controller>> controllers;
  for (const std::string& name : names) {
    StatusOr<std::unique_ptr<Controller>> made = MakeController(name, house);
    if (!made.ok()) {
      std::fprintf(stderr, "heatmpc simulate: %s\n", made.status().message().c_str());
      return made.status().code() == StatusCode::kNotFound ? 2 : 1;
    }
    controllers.push_back(std::move(made).value());
  }

  ScenarioRequest request;
  request.name = scenario_name;
  request.days = static_cast<int>(days);
  request.seed = static_cast<uint64_t>(seed);
  request.shared_data_dir = data_dir;
  StatusOr<Scenario> scenario = BuildScenario(request, house);
  if (!scenario.ok()) {
    std::fprintf(stderr, "heatmpc simulate: scenario %s: %s\n", scenario_name.c_str(),
                 scenario.status().message().c_str());
    return scenario.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  std::fprintf(stderr, "scenario %s: %s, %.1f days\n", scenario->name.c_str(),
               scenario->description.c_str(), scenario->duration_s() / 86400.0);

  ClosedLoopOptions options;
  options.plant.seed = static_cast<uint64_t>(seed);
  options.plant.parameter_perturbation = perturbation;
  options.forecast.seed = static_cast<uint64_t>(seed) + 1000;
  options.forecast.perfect = perfect;
  options.kpis.band_k = band_k;
  if (plot_dir) std::filesystem::create_directories(*plot_dir);

  std::vector<ClosedLoopResult> results;
  for (auto& controller : controllers) {
    if (progress) {
      const std::string label = controller->name();
      const double total_days = scenario->duration_s() / 86400.0;
      options.progress = [label, total_days](double fraction) {
        std::fprintf(stderr, "\r%s: %5.1f%% (day %.1f of %.0f)", label.c_str(), 100.0 * fraction,
                     fraction * total_days, total_days);
        if (fraction >= 1.0) std::fprintf(stderr, "\n");
      };
    }
    StatusOr<ClosedLoopResult> r = RunClosedLoop(house, *scenario, *controller, options);
    if (!r.ok()) {
      std::fprintf(stderr, "heatmpc simulate: %s\n", r.status().message().c_str());
      return 1;
    }
    const Kpis& k = r->kpis;
    const std::string worst =
        k.worst_room >= 0 ? house.rooms[static_cast<size_t>(k.worst_room)].id : std::string("-");
    std::printf(
        "%-4s discomfort %.2f K h (cold %.2f, warm %.2f; mean room %.2f, worst %.2f in %s), "
        "RMS mean-temperature error %.4f K, heat %.1f kWh, electricity %.1f kWh, grid %.1f kWh, "
        "cost %.2f DKK, %lld compressor starts, %lld low-load stops, %lld fallback steps, step "
        "%.3f ms median / %.3f ms p99, wall %.2f s\n",
        r->controller.c_str(), k.discomfort_kh, k.discomfort_cold_kh, k.discomfort_warm_kh,
        k.discomfort_kh_mean_room, k.discomfort_kh_worst_room, worst.c_str(), k.comfort_rms_mean_k,
        k.heat_kwh, k.energy_kwh, k.grid_energy_kwh, k.cost_dkk,
        static_cast<long long>(k.compressor_starts), static_cast<long long>(k.low_load_stops),
        static_cast<long long>(k.fallback_steps), k.step_ms_median, k.step_ms_p99, r->wall_s);
    std::string csv =
        csv_path ? (compare ? WithSuffix(*csv_path, r->controller) : *csv_path) : std::string();
    if (plot_dir && csv.empty()) csv = *plot_dir + "/" + r->controller + ".csv";
    if (!csv.empty() && !WriteCsv(csv, house, *r)) {
      std::fprintf(stderr, "heatmpc simulate: cannot write %s\n", csv.c_str());
      return 1;
    }
    if (plot_dir && !Plot(*plot_dir, std::filesystem::absolute(csv).string(), house, r->controller,
                          r->controller + " on " + scenario->name)) {
      return 1;
    }
    results.push_back(std::move(*r));
  }

  if (json_path) {
    nlohmann::json doc = {{"scenario", scenario->name},
                          {"description", scenario->description},
                          {"days", scenario->duration_s() / 86400.0},
                          {"seed", seed},
                          {"plant_perturbation", perturbation},
                          {"discomfort_band_k", band_k}};
    for (const ClosedLoopResult& r : results) doc[r.controller] = KpiJson(r, house);
    std::ofstream out(*json_path);
    out << doc.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "heatmpc simulate: cannot write %s\n", json_path->c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace heatmpc::cli
