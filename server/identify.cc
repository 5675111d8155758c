// heatmpc identify: grey-box identification of the multi-zone model (issue 10,
// docs/identification.md) from closed-loop history generated on the plant twin or read
// from a `heatmpc simulate --csv` file. Writes the fitted house file and a JSON report.
#include "server/identify.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/identification/identification.h"
#include "core/io/house_file.h"
#include "core/io/scenario_files.h"
#include "core/io/time_series_files.h"
#include "core/sim/closed_loop.h"
#include "core/sim/controller_factory.h"
#include "db/store.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"
#include "server/data_dir_lock.h"
#include "server/resources.h"
#include "service/identification_data.h"
#include "service/model_report.h"
#include "service/stored_sample.h"
#include "service/wire_input.h"

namespace heatmpc::cli {

IdentificationData IdentificationDataFromRows(const HouseConfig& house,
                                              const std::vector<TimeSeriesRow>& rows,
                                              const std::string& source) {
  IdentificationData data;
  for (const RoomConfig& r : house.rooms) data.room_ids.push_back(r.id);
  data.sample_time_s = 900.0;
  data.source = source;
  for (size_t k = 1; k < rows.size(); ++k) {
    IdentificationSample s;
    s.time_s = rows[k].time_s;
    for (double t : rows[k - 1].room_temperature_k) s.room_temperature_k.emplace_back(t);
    s.outdoor_temperature_k = rows[k].outdoor_temperature_k;
    s.solar_irradiance_w_m2 = rows[k].solar_irradiance_w_m2;
    s.supply_temperature_k = rows[k].supply_temperature_k;
    s.valves_open = rows[k].valves_open;
    // The compressor ran in the period: the water carried heat (the command alone does not
    // say so; the twin stops at low load on its own).
    s.heat_pump_on = rows[k].compressor_on_fraction > 0.0;
    // Heat into the floors, the period's mean: P_h of eq. 3.34 for the return factors.
    if (std::isfinite(rows[k].heat_w)) s.heat_w = rows[k].heat_w;
    // The compressor's power for the COP factor, only when it ran the whole period.
    if (rows[k].compressor_on_fraction >= 0.999 && std::isfinite(rows[k].electric_w)) {
      s.electric_w = rows[k].electric_w;
    }
    data.samples.push_back(std::move(s));
  }
  return data;
}

namespace {

constexpr const char* kCommand = "identify";

struct IdentifyCommandOptions {
  std::string house;
  long long simulate_seed = -1;  // >= 0: generate the history on the twin with this seed
  double perturbation = 0.25;
  int days = 14;  // fit window
  double holdout_days = 3.0;
  std::string controller = "rbc";
  std::string scenario = "synthetic";
  std::string data_dir;
  std::string csv;          // a `heatmpc simulate --csv` file to fit instead
  std::string server_data;  // a `heatmpc serve` data folder to fit a stored house from
  std::string house_id = "default";
  std::string from, to;  // ISO-8601; default: the newest days + holdout-days
  std::string out_house, json;
  int max_iterations = 40;
  bool single_stage = false;
  bool no_internal_gains = false;
  double validation_disturbance_w2 = 0.0;
  bool sensor_noise = false;
  bool daily_gains = false;
  bool single_zone = false;
};

StatusOr<std::vector<TimeSeriesRow>> ReadSimulateCsv(const HouseConfig& house,
                                                     const std::string& path) {
  std::vector<std::string> columns = {"outdoor_c", "irradiance_w_m2", "supply_c",
                                      "compressor_on_fraction", "heat_w"};
  for (const RoomConfig& r : house.rooms) columns.push_back("room_" + r.id + "_c");
  for (const RoomConfig& r : house.rooms) columns.push_back("valve_" + r.id);
  StatusOr<NamedColumnTable> table = ReadNamedColumnCsv(path, "time", columns);
  if (!table.ok()) return table.status();
  const size_t n = house.rooms.size();
  std::vector<TimeSeriesRow> rows;
  for (size_t k = 0; k < table->time_s.size(); ++k) {
    auto value = [&](size_t c) { return table->columns[c][k].value_or(NAN); };
    TimeSeriesRow row;
    row.time_s = table->time_s[k];
    row.outdoor_temperature_k = KelvinFromCelsius(value(0));
    row.solar_irradiance_w_m2 = value(1);
    row.supply_temperature_k = KelvinFromCelsius(value(2));
    row.compressor_on_fraction = value(3);
    row.heat_w = value(4);
    row.electric_w = NAN;  // not read: no COP factor from a CSV
    for (size_t i = 0; i < n; ++i) {
      row.room_temperature_k.push_back(KelvinFromCelsius(value(5 + i)));
      row.valves_open.push_back(value(5 + n + i) > 0.5);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

struct TwinHistory {
  std::vector<TimeSeriesRow> rows;            // days + holdout_days, plus the row before the first
  std::optional<HouseConfig> physical_house;  // Plant::perturbed_house()
  std::string source;
};

// Runs the controller against the twin for the fit and holdout days. kNotFound: unknown
// controller.
StatusOr<TwinHistory> GenerateTwinHistory(const HouseConfig& house,
                                          const IdentifyCommandOptions& o) {
  StatusOr<std::unique_ptr<Controller>> controller = MakeController(o.controller, house);
  if (!controller.ok()) return controller.status();
  ScenarioRequest request;
  request.name = o.scenario;
  // One more day than asked: the first row has no temperature before it
  // (IdentificationDataFromRows).
  request.days = o.days + static_cast<int>(std::ceil(o.holdout_days)) + 1;
  request.seed = static_cast<uint64_t>(o.simulate_seed);
  request.shared_data_dir = o.data_dir.empty() ? ScenarioDataDir() : o.data_dir;
  StatusOr<Scenario> scenario = BuildScenario(request, house);
  if (!scenario.ok()) {
    return Status(scenario.status().code(),
                  "scenario " + o.scenario + ": " + scenario.status().message());
  }
  ClosedLoopOptions options;
  options.plant.seed = static_cast<uint64_t>(o.simulate_seed);
  options.plant.parameter_perturbation = o.perturbation;
  options.plant.internal_gains = !o.no_internal_gains;
  options.forecast.seed = static_cast<uint64_t>(o.simulate_seed) + 1000;
  StatusOr<ClosedLoopResult> run = RunClosedLoop(house, *scenario, **controller, options);
  if (!run.ok()) return run.status();
  TwinHistory history;
  history.rows = std::move(run->rows);
  // Trim to days + holdout (the scenario may be longer than asked).
  const size_t wanted = static_cast<size_t>((o.days + o.holdout_days) * 96.0) + 1;
  if (history.rows.size() > wanted) history.rows.resize(wanted);
  StatusOr<Plant> plant = Plant::Create(house, options.plant, scenario->start_time_s, request.days);
  if (plant.ok()) history.physical_house = plant->perturbed_house();
  char text[200];
  std::snprintf(text, sizeof(text),
                "twin: scenario %s, plant seed %lld, perturbation %.2f, controller %s%s",
                o.scenario.c_str(), o.simulate_seed, o.perturbation, o.controller.c_str(),
                o.no_internal_gains ? ", no internal gains" : "");
  history.source = text;
  std::fprintf(stderr, "%s: %zu rows in %.1f s\n", text, history.rows.size(), run->wall_s);
  return history;
}

// The stored samples of a house in a server's data folder (the server stopped: the folder's
// lock is taken), as the service's fit jobs read them (service/identification_data.h). The
// prior is the house's active model version unless --house is given.
StatusOr<IdentificationData> FromDataDir(const IdentifyCommandOptions& o, HouseConfig* house) {
  StatusOr<DataDirLock> lock = DataDirLock::Acquire(o.server_data);
  if (!lock.ok()) {
    return FailedPrecondition(lock.status().message() +
                              " (a running server fits with POST /api/v1/houses/" + o.house_id +
                              "/model/fits)");
  }
  auto store = db::Store::Open(o.server_data + "/heatmpc.sqlite");
  if (!store.ok()) return store.status();
  auto houses = (*store)->houses().Houses();
  if (!houses.ok()) return houses.status();
  const db::StoredHouse* stored = nullptr;
  for (const db::StoredHouse& h : *houses) {
    if (h.id == o.house_id) stored = &h;
  }
  if (stored == nullptr) return NotFound("no house '" + o.house_id + "' in " + o.server_data);
  if (o.house.empty()) {
    HouseFileResult parsed = ParseHouseJson(stored->house_json);
    if (!parsed.ok()) return Internal("the stored house file does not load");
    *house = parsed.house;
  }
  auto newest = (*store)->samples().LatestMeasurement(o.house_id);
  if (!newest.ok()) return newest.status();
  if (!*newest) return InvalidArgument("house '" + o.house_id + "' has no stored samples");
  int64_t to_s = (*newest)->time_s / 900 * 900;
  if (!o.to.empty()) {
    auto t = ParseTime(o.to);
    if (!t) return InvalidArgument("--to: not an ISO-8601 time: " + o.to);
    to_s = *t;
  }
  int64_t from_s = to_s - static_cast<int64_t>((o.days + o.holdout_days) * 86400.0);
  if (!o.from.empty()) {
    auto t = ParseTime(o.from);
    if (!t) return InvalidArgument("--from: not an ISO-8601 time: " + o.from);
    from_s = *t;
  }
  const double max_age_s = house->operation.measurement_max_age_s;
  auto records = (*store)->samples().Measurements(
      o.house_id, from_s - static_cast<int64_t>(max_age_s), to_s + 900);
  if (!records.ok()) return records.status();
  std::vector<Measurement> samples;
  for (const db::MeasurementRecord& r : *records) {
    StatusOr<Measurement> m = service::DecodeStoredSample(r.body, *house, service::InputRanges{});
    if (!m.ok()) {
      return Internal("the stored sample at " + FormatTime(r.time_s) +
                      " does not parse: " + m.status().message());
    }
    samples.push_back(std::move(m).value());
  }
  return service::BuildIdentificationData(*house, samples, from_s, to_s, max_age_s);
}

int RunIdentify(const IdentifyCommandOptions& o) {
  const bool simulate = o.simulate_seed >= 0;
  if (int(simulate) + int(!o.csv.empty()) + int(!o.server_data.empty()) != 1) {
    return UsageError(kCommand, "give exactly one of --simulate-seed, --csv and --server-data");
  }
  HouseConfig house;
  if (!LoadHouseForCommand(kCommand, o.house.empty() ? DefaultHouseFile() : o.house, &house)) {
    return 1;
  }
  std::optional<IdentificationData> stored_data;
  if (!o.server_data.empty()) {
    StatusOr<IdentificationData> read = FromDataDir(o, &house);
    if (!read.ok()) {
      std::fprintf(stderr, "heatmpc identify: %s%s%s\n", read.status().message().c_str(),
                   read.status().field().empty() ? "" : " ", read.status().field().c_str());
      return 1;
    }
    stored_data = std::move(read).value();
  }
  std::vector<TimeSeriesRow> rows;
  std::string source;
  std::optional<HouseConfig> physical_house;
  if (stored_data) {
    // Read above.
  } else if (simulate) {
    StatusOr<TwinHistory> history = GenerateTwinHistory(house, o);
    if (!history.ok()) {
      std::fprintf(stderr, "heatmpc identify: %s\n", history.status().message().c_str());
      return history.status().code() == StatusCode::kNotFound ? 2 : 1;
    }
    rows = std::move(history->rows);
    source = history->source;
    physical_house = history->physical_house;
  } else {
    StatusOr<std::vector<TimeSeriesRow>> read = ReadSimulateCsv(house, o.csv);
    if (!read.ok()) {
      std::fprintf(stderr, "heatmpc identify: %s: %s\n", o.csv.c_str(),
                   read.status().message().c_str());
      return 1;
    }
    rows = std::move(read).value();
    source = "csv: " + o.csv;
  }

  IdentificationData data =
      stored_data ? *stored_data : IdentificationDataFromRows(house, rows, source);
  if (o.sensor_noise) {
    // The twin's room sensors (PlantOptions: a fixed bias per sensor, uniform in
    // +-room_sensor_bias_k, and white noise room_sensor_noise_k), drawn from their own seed
    // so the history is the same for every controller.
    const PlantOptions sensors;
    std::mt19937_64 rng(static_cast<uint64_t>(o.simulate_seed) * 7919 + 17);
    std::uniform_real_distribution<double> bias(-sensors.room_sensor_bias_k,
                                                sensors.room_sensor_bias_k);
    std::normal_distribution<double> noise(0.0, sensors.room_sensor_noise_k);
    std::vector<double> offset_k(house.rooms.size());
    for (double& b : offset_k) b = bias(rng);
    for (IdentificationSample& s : data.samples) {
      for (size_t i = 0; i < offset_k.size(); ++i) {
        if (s.room_temperature_k[i]) *s.room_temperature_k[i] += offset_k[i] + noise(rng);
      }
    }
    data.source += ", room sensors with noise and bias";
  }
  IdentificationOptions options;
  options.holdout_s = o.holdout_days * 86400.0;
  options.max_iterations = o.max_iterations;
  options.staged = !o.single_stage;
  options.prediction.heat_disturbance_variance_w2 = o.validation_disturbance_w2;
  options.fit_daily_gains = o.daily_gains;
  options.fit_single_zone = o.single_zone;
  StatusOr<IdentificationResult> result = Identify(house, data, options);
  if (!result.ok()) {
    std::fprintf(stderr, "heatmpc identify: %s\n", result.status().message().c_str());
    return 1;
  }
  std::vector<std::vector<double>> physical;
  if (physical_house) {
    StatusOr<std::vector<std::vector<double>>> rms =
        PredictionRmsK(*physical_house, data, result->fit_samples, options.prediction, nullptr);
    if (rms.ok()) physical = std::move(rms).value();
  }
  nlohmann::json report =
      service::IdentificationReportJson(*result, physical.empty() ? nullptr : &physical);
  // The COP factor (docs/identification.md); null where no sample reports electric power.
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  report["cop"] = {{"samples", result->cop_samples},
                   {"factor", number(result->cop_factor)},
                   {"factor_std", number(result->cop_factor_std)},
                   {"holdout_rms_old_w", number(result->cop_rms_old_w)},
                   {"holdout_rms_new_w", number(result->cop_rms_new_w)}};
  std::fprintf(stderr,
               "%s\nfit: %d iterations, %d simulations, %.1f s; fit-window RMS %.3f -> %.3f K\n",
               result->reason.c_str(), result->fit.iterations, result->fit.simulations,
               result->fit.wall_s, result->fit.fit_rms_old_k, result->fit.fit_rms_new_k);
  if (result->heat_samples > 0) {
    std::fprintf(stderr, "heat model (eq. 3.34) on the holdout: RMS %.0f -> %.0f W (%d samples)\n",
                 result->heat_rms_old_w, result->heat_rms_new_w, result->heat_samples);
  }
  if (result->cop_samples > 0) {
    std::fprintf(
        stderr, "COP factor (eq. 4.18): %.4f +- %.4f from %d samples; holdout RMS %.0f -> %.0f W\n",
        result->cop_factor, result->cop_factor_std, result->cop_samples, result->cop_rms_old_w,
        result->cop_rms_new_w);
  }
  const SingleZoneIdentification& sz = result->single_zone;
  std::fprintf(stderr, "single-zone model (thesis 4.2): %s\n", sz.reason.c_str());
  if (sz.fitted) {
    std::fprintf(stderr,
                 "single-zone fit: %d iterations, %.2f s; fit-window RMS %.3f -> %.3f K; mean room "
                 "%gh RMS %.3f -> %.3f K\n",
                 sz.fit.iterations, sz.fit.wall_s, sz.fit.fit_rms_old_k, sz.fit.fit_rms_new_k,
                 result->horizons_h.back(), sz.old_rms_k.back(), sz.new_rms_k.back());
    for (const IdentifiedParameter& p : sz.parameters) {
      std::fprintf(stderr, "  %-40s %.4g -> %.4g (+- %.2g)\n", p.path.c_str(), p.old_value,
                   p.new_value, p.std_error);
    }
  }
  std::fprintf(stderr, "room   24h RMS old -> new%s\n", physical.empty() ? "" : " (physical)");
  for (size_t i = 0; i < result->rooms.size(); ++i) {
    const RoomPredictionRms& room = result->rooms[i];
    std::fprintf(stderr, "%-5s  %.3f -> %.3f", room.room_id.c_str(), room.old_rms_k.back(),
                 room.new_rms_k.back());
    if (!physical.empty()) std::fprintf(stderr, " (%.3f)", physical[i].back());
    std::fprintf(stderr, "\n");
  }
  if (!o.json.empty()) {
    std::ofstream out(o.json);
    out << report.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "heatmpc identify: cannot write %s\n", o.json.c_str());
      return 1;
    }
  } else {
    std::printf("%s\n", report.dump(2).c_str());
  }
  if (!o.out_house.empty()) {
    // Written whether or not accepted: the report says whether to adopt it.
    std::ofstream out(o.out_house);
    out << HouseToJson(result->house) << "\n";
    if (!out) {
      std::fprintf(stderr, "heatmpc identify: cannot write %s\n", o.out_house.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace

// heatmpc bench identify: the fit time of Identify on twin history, repeated.
int RunBenchIdentify(const IdentifyCommandOptions& o, int repeats, bool as_json) {
  HouseConfig house;
  if (!LoadHouseForCommand("bench identify", o.house.empty() ? DefaultHouseFile() : o.house,
                           &house)) {
    return 1;
  }
  StatusOr<TwinHistory> history = GenerateTwinHistory(house, o);
  if (!history.ok()) {
    std::fprintf(stderr, "heatmpc bench identify: %s\n", history.status().message().c_str());
    return 1;
  }
  const IdentificationData data = IdentificationDataFromRows(house, history->rows, history->source);
  IdentificationOptions options;
  options.holdout_s = o.holdout_days * 86400.0;
  options.fit_daily_gains = o.daily_gains;
  options.fit_single_zone = o.single_zone;
  std::vector<double> wall_s, cpu_s;
  IdentificationResult last;
  for (int i = 0; i < repeats; ++i) {
    // Process CPU time as well as wall time: on a shared machine the wall time says more
    // about the other work than about the fit (Identify runs on one thread).
    const std::clock_t cpu_start = std::clock();
    StatusOr<IdentificationResult> r = Identify(house, data, options);
    cpu_s.push_back(static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC);
    if (!r.ok()) {
      std::fprintf(stderr, "heatmpc bench identify: %s\n", r.status().message().c_str());
      return 1;
    }
    wall_s.push_back(r->fit.wall_s);
    last = std::move(r).value();
  }
  const TimingSummary t = Summarise(wall_s);
  const TimingSummary cpu = Summarise(cpu_s);
  nlohmann::json j = {{"rooms", house.rooms.size()},
                      {"inner_walls", house.inner_walls.size()},
                      {"fit_samples", last.fit_samples},
                      {"holdout_samples", last.holdout_samples},
                      {"repeats", repeats},
                      {"wall_s_median", t.median},
                      {"wall_s_max", t.max},
                      {"iterations", last.fit.iterations},
                      {"simulations", last.fit.simulations},
                      {"cpu_s_median", cpu.median},
                      {"cpu_s_max", cpu.max},
                      {"ms_per_simulation", 1000.0 * t.median / last.fit.simulations},
                      {"accepted", last.accepted},
                      {"daily_gains", o.daily_gains},
                      {"single_zone", o.single_zone},
                      // The single-zone fit and its validation, inside wall_s (last repeat).
                      {"single_zone_wall_s", last.single_zone.fit.wall_s},
                      {"single_zone_iterations", last.single_zone.fit.iterations},
                      // A nightly refit of a fleet, one fit after another on one core.
                      {"fleet_100_houses_one_core_s", 100.0 * cpu.median}};
  if (as_json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf(
        "grey-box fit (%zu rooms, %d samples, %d held out): median %.2f s wall, %.2f s CPU "
        "(max %.2f s wall), %d iterations, %d simulations (%.2f ms each), %s; 100 houses on "
        "one core: %.0f s\n",
        house.rooms.size(), last.fit_samples, last.holdout_samples, t.median, cpu.median, t.max,
        last.fit.iterations, last.fit.simulations, 1000.0 * t.median / last.fit.simulations,
        last.accepted ? "accepted" : "not accepted", 100.0 * cpu.median);
  }
  return 0;
}

void AddBenchIdentify(CLI::App* bench, CommandRun* run) {
  auto o = std::make_shared<IdentifyCommandOptions>();
  o->simulate_seed = 1;
  auto repeats = std::make_shared<int>(3);
  CLI::App* c =
      bench->add_subcommand("identify", "time the grey-box fit (heatmpc identify) on twin history");
  c->add_option("--house", o->house, "house file (default bk2020)")
      ->check(ReadableFile("house file"));
  c->add_option("--days", o->days, "days of history to fit (default 14)")
      ->check(CLI::Range(2, 365));
  c->add_option("--seed", o->simulate_seed, "plant seed (default 1)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--repeats", *repeats, "fits timed (default 3)")->check(CLI::Range(1, 100));
  c->add_flag("--daily-gains", o->daily_gains, "also fit the daily internal-gains profiles");
  c->add_flag("--single-zone", o->single_zone,
              "also fit the single-zone model (to see what it costs)");
  auto as_json = std::make_shared<bool>(false);
  c->add_flag("--json", *as_json, "JSON output");
  c->callback([o, repeats, as_json, run] {
    *run = [o, repeats, as_json] { return RunBenchIdentify(*o, *repeats, *as_json); };
  });
}

void AddIdentifyCommand(CLI::App* parent, CommandRun* run) {
  auto o = std::make_shared<IdentifyCommandOptions>();
  CLI::App* c = parent->add_subcommand(
      kCommand,
      "fit the multi-zone model's parameters to history (twin or CSV), validate on held-out "
      "days, write the fitted house and a JSON report (docs/identification.md)");
  c->add_option("--house", o->house, "the current house file, the prior (default bk2020)")
      ->check(ReadableFile("house file"));
  c->add_option("--simulate-seed", o->simulate_seed,
                "generate the history on the plant twin with this seed")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--perturbation", o->perturbation, "twin parameter perturbation (default 0.25)")
      ->check(CLI::Range(0.0, 0.9));
  c->add_option("--days", o->days, "days of history to fit (default 14)")
      ->check(CLI::Range(1, 365));
  c->add_option("--holdout-days", o->holdout_days,
                "days after the fit window for validation (default 3; with --csv the last ones)")
      ->check(CLI::Range(1.1, 60.0));
  c->add_option("--controller", o->controller, "controller on the twin: rbc (default) or mpc");
  c->add_option("--scenario", o->scenario, "scenario for the twin (default synthetic)");
  c->add_option("--data-dir", o->data_dir, "scenario data folder (default <share>/data)");
  c->add_option("--csv", o->csv, "fit a `heatmpc simulate --csv` file instead")
      ->check(ReadableFile("CSV file"));
  c->add_option("--server-data", o->server_data,
                "fit a house stored in this `heatmpc serve` data folder (the server stopped; a "
                "running server fits with POST .../model/fits)")
      ->check(CLI::ExistingDirectory);
  c->add_option("--house-id", o->house_id, "with --server-data: the house (default default)");
  c->add_option("--from", o->from,
                "with --server-data: window start, ISO-8601 (default: --days + --holdout-days "
                "before --to)");
  c->add_option("--to", o->to, "with --server-data: window end (default: the newest sample)");
  c->add_option("--out-house", o->out_house, "write the fitted house file here");
  c->add_option("--json", o->json, "write the report here (default: stdout)");
  c->add_option("--max-iterations", o->max_iterations,
                "Levenberg-Marquardt iterations per stage (default 40)")
      ->check(CLI::Range(1, 1000));
  c->add_flag("--no-internal-gains", o->no_internal_gains,
              "twin without occupants, cooking and appliances (what the model cannot know)");
  c->add_option("--validation-disturbance-w2", o->validation_disturbance_w2,
                "predict with the EKF's offset-free heat disturbances of this random-walk "
                "variance, W^2 per sample (default 0: the model alone)")
      ->check(CLI::Range(0.0, 1e6));
  c->add_flag("--sensor-noise", o->sensor_noise,
              "add the twin's room-sensor noise (0.1 K) and bias (+-0.1 K) to the history");
  c->add_flag("--single-stage", o->single_stage, "fit everything at once (no staged start)");
  c->add_flag("--daily-gains", o->daily_gains,
              "also fit each room's daily internal-gains profile (24 hourly values, W)");
  c->add_flag("--single-zone", o->single_zone,
              "also fit the single-zone model (thesis 4.2), with its own validation; off by "
              "default (docs/identification.md)");
  c->callback([o, run] { *run = [o] { return RunIdentify(*o); }; });
}

}  // namespace heatmpc::cli
