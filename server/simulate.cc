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
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/control_loop_controller.h"
#include "core/io/scenario_files.h"
#include "core/sim/actuation_comparison.h"
#include "core/sim/closed_loop.h"
#include "core/sim/controller_factory.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"
#include "server/resources.h"
#include "server/simulate_campaign.h"
#include "service/wire_input.h"
#include "service/wire_output.h"
#include "service/wire_schedule.h"

namespace heatmpc::cli {
namespace {

constexpr const char* kCommand = "simulate";

struct SimulateOptions {
  std::string controller = "rbc";
  bool compare = false;
  std::string scenario = "synthetic";
  int days = 0;  // 0: the scenario's own length
  long long seed = 1;
  std::string house;
  std::string data_dir;
  std::string json, csv, plot;
  bool progress = false;
  double perturbation = 0.1;
  double band_k = -1.0;                           // < 0: the house file's comfort band
  double band_cold_k = -1.0, band_warm_k = -1.0;  // < 0: band_k, else the house file's
  bool perfect_forecasts = false;
  std::string via_http;
  std::string token;
  std::string house_id = "default";
  double reference_storm = 0.0;
  std::string start;
  std::string share_dir;
  bool campaign = false;
  int seeds = 6;
  double low_load_lockout_s = 10800.0;
  bool perturbation_given = false, lockout_given = false;
  int jobs = 0;
  std::vector<std::string> campaign_scenarios;
  std::vector<std::string> campaign_families;
  int campaign_fit_days = 0;
  bool campaign_fit_daily_gains = false;
  bool campaign_fit_single_zone = false;
  double campaign_fit_ekf_disturbance_w2 = -1.0;
  std::string campaign_fit_out;
  std::string schedule;          // a PUT .../schedule body (docs/schedules.md); empty: none
  bool schedule_unseen = false;  // the MPC learns each scheduled change only when it happens
  int excitation_day = -1;       // the MPC runs an excitation day on this day; -1: none
  // Installation profiles (docs/installation-profiles.md): the house's actuation section
  // replaced by the commissioned one for these; empty: the house file's.
  std::string heat_pump_profile, valve_profile;
};

// --heat-pump-profile / --valve-profile: the commissioned actuation (CommissionedActuation)
// for the named profiles, checked like a house file.
bool ApplyProfileFlags(const SimulateOptions& o, HouseConfig* house) {
  if (o.heat_pump_profile.empty() && o.valve_profile.empty()) return true;
  HeatPumpActuation pump = house->actuation.heat_pump;
  for (HeatPumpActuation p :
       {HeatPumpActuation::kSupplySetpoint, HeatPumpActuation::kHeatingCurveOffset,
        HeatPumpActuation::kSgReady, HeatPumpActuation::kEnableRelay}) {
    if (o.heat_pump_profile == HeatPumpActuationName(p)) pump = p;
  }
  ValveActuation valves = house->actuation.valves;
  for (ValveActuation v : {ValveActuation::kRelays, ValveActuation::kRoomThermostats}) {
    if (o.valve_profile == ValveActuationName(v)) valves = v;
  }
  house->actuation = CommissionedActuation(*house, pump, valves);
  if (FieldProblems problems = ValidateHouse(*house); !problems.empty()) {
    std::fprintf(stderr, "heatmpc simulate: profile: %s: %s\n", problems.front().path.c_str(),
                 problems.front().message.c_str());
    return false;
  }
  return true;
}

std::string WithSuffix(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + "-" + suffix + p.extension().string())).string();
}

// One controller's KPIs (the service's KPI JSON, service::KpisJson) and what only a
// simulation knows.
nlohmann::json KpiJson(const ClosedLoopResult& r, const HouseConfig& house) {
  const Kpis& k = r.kpis;
  nlohmann::json j = service::KpisJson(k, house);
  j["commanded_starts"] = k.commanded_starts;
  j["refused_restarts"] = k.refused_restarts;
  j["compressor_minutes_in_locks"] = k.compressor_minutes_in_locks;
  j["dimmed_minutes"] = k.dimmed_minutes;
  j["step_ms_median"] = k.step_ms_median;
  j["step_ms_p99"] = k.step_ms_p99;
  j["step_ms_max"] = k.step_ms_max;
  j["valve_configurations"] = r.valve_configurations;
  j["wall_s"] = r.wall_s;
  // The band the discomfort was counted in (the service's comfort_band_k is symmetric).
  j["comfort_band_k"] = nullptr;
  j["comfort_band_cold_k"] = k.band_cold_k;
  j["comfort_band_warm_k"] = k.band_warm_k;
  j["mean_error_k_per_room"] = k.mean_error_k_per_room;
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

int RunSimulate(const SimulateOptions& o) {
  if (!o.share_dir.empty()) SetShareDir(o.share_dir);
  const bool compare = o.compare;
  const std::string& controller_name = o.controller;
  const std::string& scenario_name = o.scenario;
  const std::string house_path = o.house.empty() ? DefaultHouseFile() : o.house;
  const std::string data_dir = o.data_dir.empty() ? ScenarioDataDir() : o.data_dir;
  auto given = [](const std::string& v) { return v.empty() ? std::nullopt : std::optional(v); };
  const std::optional<std::string> json_path = given(o.json), csv_path = given(o.csv),
                                   plot_dir = given(o.plot);
  const bool progress = o.progress || isatty(STDERR_FILENO);
  const bool perfect = o.perfect_forecasts;
  const int days = o.days;
  const long long seed = o.seed;
  const double perturbation = o.perturbation, band_k = o.band_k;
  const char* token_env = std::getenv("HEATMPC_TOKEN");
  const std::string token = !o.token.empty() ? o.token : (token_env ? token_env : "");

  HouseConfig house;
  if (!LoadHouseForCommand(kCommand, house_path, &house)) return 1;
  if (!ApplyProfileFlags(o, &house)) return 2;
  // Discomfort is counted outside the house file's comfort band (cold and warm sides), or
  // outside +- --band when that is given.
  const double band_cold_k = o.band_cold_k >= 0.0 ? o.band_cold_k
                             : band_k >= 0.0      ? band_k
                                                  : house.comfort.band_cold_k;
  const double band_warm_k = o.band_warm_k >= 0.0 ? o.band_warm_k
                             : band_k >= 0.0      ? band_k
                                                  : house.comfort.band_warm_k;
  if (!o.via_http.empty()) {
    return SimulateViaHttp(o.via_http, token, o.house_id, house, days == 0 ? 1 : days,
                           static_cast<uint64_t>(seed), o.reference_storm, o.start);
  }

  if (o.campaign) {
    CampaignOptions campaign;
    if (!o.campaign_scenarios.empty()) campaign.scenarios = o.campaign_scenarios;
    campaign.seeds = o.seeds;
    campaign.first_seed = static_cast<uint64_t>(seed);
    if (o.perturbation_given) campaign.perturbation = perturbation;
    if (o.lockout_given) campaign.low_load_lockout_s = o.low_load_lockout_s;
    campaign.band_cold_k = band_cold_k;
    campaign.band_warm_k = band_warm_k;
    if (!o.campaign_families.empty()) campaign.families = o.campaign_families;
    campaign.days = days;
    campaign.jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
    campaign.data_dir = data_dir;
    campaign.json = o.json;
    campaign.fit_days = o.campaign_fit_days;
    campaign.fit_daily_gains = o.campaign_fit_daily_gains;
    campaign.fit_single_zone = o.campaign_fit_single_zone;
    campaign.fit_ekf_disturbance_w2 = o.campaign_fit_ekf_disturbance_w2;
    campaign.fit_out_dir = o.campaign_fit_out;
    return RunCampaign(house, campaign);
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
  request.days = days;
  request.seed = static_cast<uint64_t>(seed);
  request.shared_data_dir = data_dir;
  StatusOr<Scenario> scenario = BuildScenario(request, house);
  if (!scenario.ok()) {
    std::fprintf(stderr, "heatmpc simulate: scenario %s: %s\n", scenario_name.c_str(),
                 scenario.status().message().c_str());
    return scenario.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  if (!o.schedule.empty()) {
    // The same JSON and the same rules as PUT .../schedule: the scenario's references become
    // the manual ones the schedule overrides, for every controller and for the KPIs.
    std::ifstream in(o.schedule);
    std::stringstream text;
    text << in.rdbuf();
    StatusOr<nlohmann::json> body = service::ParseJsonBody(text.str());
    ReferenceSchedule schedule;
    Status parsed =
        !in ? NotFound("cannot read the file")
            : (body.ok() ? service::ParseSchedule(*body, house, &schedule) : body.status());
    if (parsed.ok()) {
      parsed = ApplySchedule(schedule, static_cast<int>(house.rooms.size()), &*scenario);
    }
    if (!parsed.ok()) {
      std::fprintf(stderr, "heatmpc simulate: --schedule %s: %s%s%s\n", o.schedule.c_str(),
                   parsed.field().c_str(), parsed.field().empty() ? "" : ": ",
                   parsed.message().c_str());
      return 2;
    }
    scenario->description += "; references from the schedule " + o.schedule;
    if (o.schedule_unseen) {
      scenario->references_scheduled = false;
      scenario->description += " (not told ahead)";
    }
  }
  if (o.excitation_day >= 0) {
    // docs/identification.md, "The excitation day": the hierarchy's valves follow the
    // excitation rotation for that day of the scenario; a thermostat has no such day.
    bool applied = false;
    for (const std::unique_ptr<Controller>& c : controllers) {
      if (auto* mpc = dynamic_cast<ControlLoopController*>(c.get())) {
        mpc->SetExcitationStart(scenario->start_time_s + int64_t{o.excitation_day} * 86400);
        applied = true;
      }
    }
    if (!applied) {
      std::fprintf(stderr, "heatmpc simulate: --excitation-day needs the mpc controller\n");
      return 2;
    }
    scenario->description += "; excitation day " + std::to_string(o.excitation_day);
  }
  std::fprintf(stderr, "scenario %s: %s, %.1f days\n", scenario->name.c_str(),
               scenario->description.c_str(), scenario->duration_s() / 86400.0);

  ClosedLoopOptions options;
  options.plant.seed = static_cast<uint64_t>(seed);
  options.plant.parameter_perturbation = perturbation;
  options.plant.internal_min_off_s = o.low_load_lockout_s;
  options.forecast.seed = static_cast<uint64_t>(seed) + 1000;
  options.forecast.perfect = perfect;
  options.kpis.band_cold_k = band_cold_k;
  options.kpis.band_warm_k = band_warm_k;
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
    if (!csv.empty() && !WriteSimulationCsv(csv, house, *r)) {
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
                          {"discomfort_band_cold_k", band_cold_k},
                          {"discomfort_band_warm_k", band_warm_k}};
    if (!o.schedule.empty()) doc["schedule"] = o.schedule;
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

}  // namespace

bool WriteSimulationCsv(const std::string& path, const HouseConfig& house,
                        const ClosedLoopResult& r) {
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

void AddSimulateCommand(CLI::App* parent, CommandRun* run) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* c = parent->add_subcommand(
      kCommand,
      "closed-loop simulation of a controller on the plant simulator (docs/simulation.md)");
  std::string registered;
  for (const ControllerEntry& e : RegisteredControllers()) {
    registered += (registered.empty() ? "" : ", ") + std::string(e.name);
  }
  c->footer(
      "With --via-http http://HOST:PORT the plant simulator drives house --house-id (default "
      "'default') of a running server instead: measurements every 15 minutes, forecasts every "
      "hour, setpoints read back and applied; the token defaults to $HEATMPC_TOKEN, --house is "
      "the plant's nominal house, and the run prints slots, control steps, heat-pump switches "
      "and setpoint sources as JSON (KPIs come from GET .../kpis).");
  CLI::Option* controller =
      c->add_option("--controller", o->controller, "controller to run: " + registered)
          ->capture_default_str();
  c->add_flag("--compare", o->compare, "run rbc and mpc on the same plant, weather, prices, seeds")
      ->excludes(controller);
  c->add_option("--scenario", o->scenario,
                "synthetic, thesis (28 days from 1 Jan, 20 C then 22 C after 14 days), "
                "dtu-2021-01, dtu-2024-12 (DTU Lyngby weather + DK2 prices)")
      ->check(CLI::IsMember({"synthetic", "thesis", "dtu-2021-01", "dtu-2024-12"}))
      ->capture_default_str();
  c->add_option("--days", o->days, "simulated days (default: the scenario's length)")
      ->check(CLI::Range(1, 60));
  c->add_option("--seed", o->seed,
                "plant perturbation, sensor noise, gains, forecast errors, synthetic weather")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--house", o->house, "the house file (default <share>/houses/bk2020.json)")
      ->check(ReadableFile("house file"));
  c->add_option(
       "--data-dir", o->data_dir,
       "scenario data folder (default <share>/data; another needs its layout, data/README.md)")
      ->check(CLI::ExistingDirectory);
  c->add_option("--json", o->json, "KPIs as JSON, an object keyed by controller name");
  c->add_option("--csv", o->csv,
                "15-minute time series (with --compare one file per controller, the name "
                "before the extension)");
  c->add_option("--excitation-day", o->excitation_day,
                "run an excitation day (a rotation of valve openings inside the comfort band, "
                "docs/identification.md) on this day of the scenario, 0 = the first; mpc only")
      ->check(CLI::Range(0, 59));
  c->add_option("--plot", o->plot, "PNG charts via gnuplot, with the script and data used");
  c->add_flag("--progress", o->progress, "progress on stderr (default: when it is a terminal)");
  c->add_option("--perturbation", o->perturbation, "plant parameter perturbation factor")
      ->check(CLI::Range(0.0, 0.9))
      ->each([o](const std::string&) { o->perturbation_given = true; })
      ->capture_default_str();
  c->add_option("--band", o->band_k,
                "symmetric comfort band half-width for discomfort, K (default: the house file's "
                "comfort.band_cold_k and band_warm_k)")
      ->check(CLI::Range(0.0, 10.0));
  c->add_option("--band-cold", o->band_cold_k,
                "discomfort counts below reference - K (overrides --band and the house file)")
      ->check(CLI::Range(0.0, 10.0));
  c->add_option("--band-warm", o->band_warm_k,
                "discomfort counts above reference + K (overrides --band and the house file)")
      ->check(CLI::Range(0.0, 10.0));
  c->add_flag("--perfect-forecasts", o->perfect_forecasts,
              "forecasts equal to the truth (the thesis's setting)");
  CLI::Option* via = c->add_option("--via-http", o->via_http,
                                   "drive a running server at http://HOST:PORT instead");
  c->add_option("--token", o->token, "write token for --via-http (default $HEATMPC_TOKEN)")
      ->needs(via);
  c->add_option("--house-id", o->house_id, "house driven with --via-http")
      ->needs(via)
      ->capture_default_str();
  c->add_option("--reference-storm", o->reference_storm,
                "with --via-http: after each slot, with this probability, 1-3 rooms get a new "
                "reference in [19, 23] C")
      ->needs(via)
      ->check(CLI::Range(0.0, 1.0));
  c->add_option("--start", o->start,
                "with --via-http: first slot to drive (ISO-8601); default: the slot after the "
                "house's newest stored data, and 2021-01-01 for a house without any")
      ->needs(via);
  via->excludes(c->get_option("--compare"))->excludes(controller);
  CLI::Option* campaign = c->add_flag(
      "--campaign", o->campaign,
      "rbc against mpc on --seeds plant seeds (from --seed) x --scenarios, perturbation 0.25 and "
      "a 3 h low-load lockout unless given, in parallel (docs/simulation.md, Campaign)");
  campaign->excludes(controller)->excludes(c->get_option("--compare"))->excludes(via);
  c->add_option("--seeds", o->seeds, "with --campaign: number of plant seeds")
      ->needs(campaign)
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  c->add_option("--scenarios", o->campaign_scenarios,
                "with --campaign: periods (default dtu-2021-01 dtu-2024-12)")
      ->needs(campaign)
      ->check(CLI::IsMember({"synthetic", "thesis", "dtu-2021-01", "dtu-2024-12"}));
  c->add_option("--families", o->campaign_families,
                "with --campaign: plant families (default uniform lognormal): uniform = every "
                "parameter times 1 + 0.25 u; lognormal = times exp(0.15 z) with a 30-minute "
                "supply lag (docs/comfort-every-room.md)")
      ->needs(campaign)
      ->check(CLI::IsMember({"uniform", "lognormal"}));
  c->add_option("--fit-days", o->campaign_fit_days,
                "with --campaign: shadow mode, then the fitted house: fit the model to this "
                "many days of the thermostat run (plus 3 held out) and run the MPC again on it")
      ->needs(campaign)
      ->check(CLI::Range(2, 60));
  c->add_flag("--fit-daily-gains", o->campaign_fit_daily_gains,
              "with --fit-days: also fit the daily internal-gains profiles")
      ->needs("--fit-days");
  c->add_flag("--fit-single-zone", o->campaign_fit_single_zone,
              "with --fit-days: also fit the single-zone section (the flex MPC's model)")
      ->needs("--fit-days");
  c->add_option("--fit-ekf-disturbance-w2", o->campaign_fit_ekf_disturbance_w2,
                "with --fit-days: the fitted house's EKF heat-disturbance variance, W^2 per "
                "sample (default: the house file's)")
      ->needs("--fit-days")
      ->check(CLI::Range(0.0, 1e6));
  c->add_option(
       "--fit-out", o->campaign_fit_out,
       "with --fit-days: a folder for each run's fitted house (JSON) and the 15-minute "
       "series of the thermostat and both MPC runs (CSV), to see why a room did what it did")
      ->needs("--fit-days")
      ->check(CLI::ExistingDirectory);
  c->add_option("--jobs", o->jobs, "with --campaign: parallel runs (default: the cores)")
      ->needs(campaign)
      ->check(CLI::Range(1, 64));
  c->add_option("--low-load-lockout", o->low_load_lockout_s,
                "plant: compressor rest after a low-load stop, s (default 10800: a real pump "
                "locks out for 3 h, thesis 4.3)")
      ->check(CLI::Range(0.0, 86400.0))
      ->each([o](const std::string&) { o->lockout_given = true; });
  c->add_option("--schedule", o->schedule,
                "weekly reference schedule, the JSON of PUT .../schedule (docs/schedules.md): "
                "every controller follows it and the MPC plans with it ahead")
      ->check(ReadableFile("schedule file"));
  c->add_flag("--schedule-unseen", o->schedule_unseen,
              "with --schedule: the MPC is not told the schedule ahead, only the references in "
              "force (to measure what the look-ahead is worth)")
      ->needs("--schedule");
  c->add_option("--heat-pump-profile", o->heat_pump_profile,
                "installation profile of the heat pump, with the curve commissioned from the "
                "house (docs/installation-profiles.md); the plant's hardware executes it")
      ->check(
          CLI::IsMember({"supply_setpoint", "heating_curve_offset", "sg_ready", "enable_relay"}));
  c->add_option("--valve-profile", o->valve_profile,
                "installation profile of the room valves (docs/installation-profiles.md)")
      ->check(CLI::IsMember({"relays", "room_thermostats"}));
  c->add_option("--share-dir", o->share_dir, "what the program ships with")
      ->check(CLI::ExistingDirectory);
  c->callback([o, run] { *run = [o] { return RunSimulate(*o); }; });
}

}  // namespace heatmpc::cli
