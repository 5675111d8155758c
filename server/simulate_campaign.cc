// heatmpc simulate --campaign: the MPC against the rule-based thermostat on many houses that
// are not its model (plant seeds x periods of measured weather and prices), in parallel over
// the cores, with per-room comfort split cold / warm and the targets of docs/results.
#include "server/simulate_campaign.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/identification/identification.h"
#include "core/io/house_file.h"
#include "core/io/scenario_files.h"
#include "core/sim/closed_loop.h"
#include "core/sim/controller_factory.h"
#include "server/identify.h"
#include "service/wire_output.h"

namespace heatmpc::cli {
namespace {

struct RunResult {
  std::string family;  // CampaignOptions::families
  std::string scenario;
  size_t scenario_index = 0;
  uint64_t seed = 0;
  std::string error;  // empty when both controllers ran
  Kpis rbc, mpc;
  double wall_s = 0.0;
  // Shadow-then-fit mode (CampaignOptions::fit_days > 0).
  bool fitted = false;
  Kpis mpc_fit;
  bool fit_accepted = false;
  double fit_old_rms_k = 0.0, fit_new_rms_k = 0.0, fit_wall_s = 0.0;
  std::string fit_reason;
  std::string fit_single_zone_reason;
};

// Mean over rooms of the cold and warm parts, and the room worst on each.
struct RoomSplit {
  double mean_cold_kh = 0.0, mean_warm_kh = 0.0, worst_cold_kh = 0.0, worst_warm_kh = 0.0;
  int worst_cold_room = -1, worst_warm_room = -1;
};

RoomSplit SplitRooms(const Kpis& k) {
  RoomSplit s;
  const size_t n = k.discomfort_cold_kh_per_room.size();
  for (size_t i = 0; i < n; ++i) {
    const double cold = k.discomfort_cold_kh_per_room[i], warm = k.discomfort_warm_kh_per_room[i];
    s.mean_cold_kh += cold / static_cast<double>(n);
    s.mean_warm_kh += warm / static_cast<double>(n);
    if (s.worst_cold_room < 0 || cold > s.worst_cold_kh) {
      s.worst_cold_kh = cold;
      s.worst_cold_room = static_cast<int>(i);
    }
    if (s.worst_warm_room < 0 || warm > s.worst_warm_kh) {
      s.worst_warm_kh = warm;
      s.worst_warm_room = static_cast<int>(i);
    }
  }
  return s;
}

// The plant is built from house (perturbed by the seed); the controller plans with
// controller_house (the same house, or one fitted to the plant's history).
StatusOr<ClosedLoopResult> RunOneFull(const HouseConfig& house, const HouseConfig& controller_house,
                                      const Scenario& scenario, const std::string& name,
                                      const CampaignOptions& o, const std::string& family,
                                      uint64_t seed) {
  StatusOr<std::unique_ptr<Controller>> controller = MakeController(name, controller_house);
  if (!controller.ok()) return controller.status();
  ClosedLoopOptions options;
  options.plant.seed = seed;
  if (family == "lognormal") {
    options.plant.perturbation_distribution = PerturbationDistribution::kLognormal;
    options.plant.parameter_perturbation = o.lognormal_sigma;
    options.plant.supply_time_constant_s = o.lognormal_supply_lag_s;
  } else {
    options.plant.parameter_perturbation = o.perturbation;
  }
  options.plant.internal_min_off_s = o.low_load_lockout_s;
  options.forecast.seed = seed + 1000;
  options.kpis.band_cold_k = o.band_cold_k;
  options.kpis.band_warm_k = o.band_warm_k;
  return RunClosedLoop(house, scenario, **controller, options);
}

// Shadow mode: the house ran on its own thermostats (the rbc run's rows); fit the model to
// the first fit_days + fit_holdout_days of that history, then run the MPC with the fitted
// house if the fit is accepted.
void RunFitted(const HouseConfig& house, const Scenario& scenario, const CampaignOptions& o,
               const std::vector<TimeSeriesRow>& rbc_rows, RunResult* r) {
  const size_t wanted = static_cast<size_t>((o.fit_days + o.fit_holdout_days) * 96.0) + 1;
  if (rbc_rows.size() < wanted) {
    r->error = "the period is shorter than fit_days + fit_holdout_days";
    return;
  }
  const std::vector<TimeSeriesRow> rows(rbc_rows.begin(), rbc_rows.begin() + wanted);
  const IdentificationData data =
      IdentificationDataFromRows(house, rows, "campaign: rbc on " + scenario.name);
  IdentificationOptions options;
  options.holdout_s = o.fit_holdout_days * 86400.0;
  options.fit_daily_gains = o.fit_daily_gains;
  options.fit_single_zone = o.fit_single_zone;
  StatusOr<IdentificationResult> fit = Identify(house, data, options);
  if (!fit.ok()) {
    r->error = "identify: " + fit.status().message();
    return;
  }
  r->fit_accepted = fit->accepted;
  r->fit_reason = fit->reason;
  r->fit_single_zone_reason = fit->single_zone.reason;
  r->fit_old_rms_k = fit->old_total_rms_k;
  r->fit_new_rms_k = fit->new_total_rms_k;
  r->fit_wall_s = fit->fit.wall_s;
  const std::string out_prefix = o.fit_out_dir.empty()
                                     ? std::string()
                                     : o.fit_out_dir + "/" + r->family + "-" + scenario.name +
                                           "-seed" + std::to_string(r->seed);
  if (!out_prefix.empty()) {
    std::ofstream out(out_prefix + "-fitted.json");
    out << HouseToJson(fit->house) << "\n";
  }
  HouseConfig model = fit->accepted ? fit->house : house;
  if (fit->accepted && o.fit_ekf_disturbance_w2 >= 0.0) {
    model.ekf.heat_disturbance_variance_w2 = o.fit_ekf_disturbance_w2;
  }
  StatusOr<ClosedLoopResult> mpc = RunOneFull(house, model, scenario, "mpc", o, r->family, r->seed);
  if (!mpc.ok()) {
    r->error = "mpc on the fitted house: " + mpc.status().message();
    return;
  }
  r->mpc_fit = mpc->kpis;
  r->fitted = true;
  if (!out_prefix.empty() && !WriteSimulationCsv(out_prefix + "-mpc-fitted.csv", house, *mpc)) {
    r->error = "cannot write " + out_prefix + "-mpc-fitted.csv";
  }
}

// A target holds when measured <= limit; a baseline of zero needs the MPC at zero too.
bool Within(double mpc, double rbc, double factor) { return mpc <= factor * rbc + 1e-9; }

struct Totals {
  int runs = 0;
  double rbc_cost = 0, mpc_cost = 0, rbc_grid = 0, mpc_grid = 0;
  double rbc_mean_zone = 0, mpc_mean_zone = 0;
  int64_t rbc_starts = 0, mpc_starts = 0, mpc_fallbacks = 0;
  int cost_met = 0, mean_zone_met = 0, worst_zone_met = 0, starts_met = 0, fallback_met = 0;
};

void Add(const RunResult& r, Totals* t) {
  ++t->runs;
  t->rbc_cost += r.rbc.cost_dkk;
  t->mpc_cost += r.mpc.cost_dkk;
  t->rbc_grid += r.rbc.grid_energy_kwh;
  t->mpc_grid += r.mpc.grid_energy_kwh;
  t->rbc_mean_zone += r.rbc.discomfort_kh_mean_room;
  t->mpc_mean_zone += r.mpc.discomfort_kh_mean_room;
  t->rbc_starts += r.rbc.compressor_starts;
  t->mpc_starts += r.mpc.compressor_starts;
  t->mpc_fallbacks += r.mpc.fallback_steps;
  t->cost_met += Within(r.mpc.cost_dkk, r.rbc.cost_dkk, 0.85) ? 1 : 0;
  t->mean_zone_met +=
      Within(r.mpc.discomfort_kh_mean_room, r.rbc.discomfort_kh_mean_room, 0.7) ? 1 : 0;
  t->worst_zone_met +=
      Within(r.mpc.discomfort_kh_worst_room, r.rbc.discomfort_kh_worst_room, 1.0) ? 1 : 0;
  t->starts_met += r.mpc.compressor_starts <= r.rbc.compressor_starts ? 1 : 0;
  t->fallback_met += r.mpc.fallback_steps == 0 ? 1 : 0;
}

void PrintTotals(const std::string& label, const Totals& t) {
  if (t.runs == 0) return;
  std::printf(
      "%-12s %2d runs: cost %.1f / %.1f DKK (x%.3f), grid %.0f / %.0f kWh, mean zone %.2f / "
      "%.2f K h (x%.3f), starts %lld / %lld, MPC fallback steps %lld | targets met: cost %d/%d, "
      "mean zone %d/%d, worst zone %d/%d, starts %d/%d, no fallback %d/%d\n",
      label.c_str(), t.runs, t.mpc_cost, t.rbc_cost, t.mpc_cost / std::max(t.rbc_cost, 1e-9),
      t.mpc_grid, t.rbc_grid, t.mpc_mean_zone / t.runs, t.rbc_mean_zone / t.runs,
      t.mpc_mean_zone / std::max(t.rbc_mean_zone, 1e-9), static_cast<long long>(t.mpc_starts),
      static_cast<long long>(t.rbc_starts), static_cast<long long>(t.mpc_fallbacks), t.cost_met,
      t.runs, t.mean_zone_met, t.runs, t.worst_zone_met, t.runs, t.starts_met, t.runs,
      t.fallback_met, t.runs);
}

// The per-room targets of issue 30 for one run (docs/comfort-every-room.md): cost <= 0.85 x
// the thermostat; every room's cold K h <= the thermostat's + 1 K h and its mean error
// >= -0.1 K; warm K h summed over the rooms <= the thermostat's; starts <= the thermostat's;
// no fallback step; the MPC's control step p99 < 1 s.
struct RoomTargets {
  bool cost = false, rooms_cold = false, rooms_mean = false, warm = false, starts = false,
       no_fallback = false, step_p99 = false;
  int critical_room = -1;  // the MPC's largest cold K h
  std::string missed;      // which rooms missed, by how much
  bool all() const {
    return cost && rooms_cold && rooms_mean && warm && starts && no_fallback && step_p99;
  }
};

RoomTargets EvaluateRoomTargets(const RunResult& r, const HouseConfig& house) {
  RoomTargets t;
  const Kpis &m = r.mpc, &b = r.rbc;
  t.cost = Within(m.cost_dkk, b.cost_dkk, 0.85);
  t.rooms_cold = true;
  t.rooms_mean = true;
  char buffer[160];
  for (size_t i = 0; i < m.discomfort_cold_kh_per_room.size(); ++i) {
    const double cold = m.discomfort_cold_kh_per_room[i], base = b.discomfort_cold_kh_per_room[i];
    const double error = m.mean_error_k_per_room[i];
    if (t.critical_room < 0 || cold > m.discomfort_cold_kh_per_room[t.critical_room]) {
      t.critical_room = static_cast<int>(i);
    }
    if (cold > base + 1.0 + 1e-9) {
      t.rooms_cold = false;
      std::snprintf(buffer, sizeof(buffer), "%s%s cold %.2f K h (rbc %.2f)",
                    t.missed.empty() ? "" : "; ", house.rooms[i].id.c_str(), cold, base);
      t.missed += buffer;
    }
    if (error < -0.1) {
      t.rooms_mean = false;
      std::snprintf(buffer, sizeof(buffer), "%s%s mean %+.2f K (rbc %+.2f)",
                    t.missed.empty() ? "" : "; ", house.rooms[i].id.c_str(), error,
                    b.mean_error_k_per_room[i]);
      t.missed += buffer;
    }
  }
  t.warm = m.discomfort_warm_kh <= b.discomfort_warm_kh + 1e-9;
  t.starts = m.compressor_starts <= b.compressor_starts;
  t.no_fallback = m.fallback_steps == 0;
  t.step_p99 = m.step_ms_p99 < 1000.0;
  return t;
}

// Per run and per room: mean error, cold and warm K h, MPC / thermostat.
void PrintRooms(const std::vector<RunResult>& runs, const HouseConfig& house,
                const CampaignOptions& o) {
  std::printf(
      "\nper room, mpc / rbc: mean error K, cold K h below reference - %.2f K, warm K h above "
      "reference + %.2f K\n",
      o.band_cold_k, o.band_warm_k);
  for (const RunResult& r : runs) {
    if (!r.error.empty()) continue;
    const RoomTargets t = EvaluateRoomTargets(r, house);
    std::printf("%-9s %-12s seed %llu, critical room %s:\n", r.family.c_str(), r.scenario.c_str(),
                static_cast<unsigned long long>(r.seed),
                t.critical_room >= 0 ? house.rooms[t.critical_room].id.c_str() : "-");
    for (size_t i = 0; i < r.mpc.mean_error_k_per_room.size(); ++i) {
      std::printf("    %-5s mean %+6.2f / %+6.2f   cold %7.2f / %-7.2f  warm %7.2f / %-7.2f\n",
                  house.rooms[i].id.c_str(), r.mpc.mean_error_k_per_room[i],
                  r.rbc.mean_error_k_per_room[i], r.mpc.discomfort_cold_kh_per_room[i],
                  r.rbc.discomfort_cold_kh_per_room[i], r.mpc.discomfort_warm_kh_per_room[i],
                  r.rbc.discomfort_warm_kh_per_room[i]);
    }
  }
  std::printf(
      "\ntargets per run (cost <= 0.85 x rbc; every room cold <= rbc + 1 K h and mean error >= "
      "-0.1 K; warm summed over rooms <= rbc; starts <= rbc; no fallback; step p99 < 1 s):\n");
  std::printf("%-9s %-12s %4s  %6s  %-5s %-5s %-5s %-14s %-11s %-3s %-9s  %s\n", "family",
              "scenario", "seed", "cost", "cost", "cold", "mean", "warm mpc/rbc", "starts", "fb",
              "p99 ms", "missed");
  int met = 0, counted = 0;
  for (const RunResult& r : runs) {
    if (!r.error.empty()) continue;
    const RoomTargets t = EvaluateRoomTargets(r, house);
    ++counted;
    met += t.all() ? 1 : 0;
    auto yes = [](bool v) { return v ? "yes" : "NO"; };
    char warm[32], starts[24];
    std::snprintf(warm, sizeof(warm), "%.1f/%.1f", r.mpc.discomfort_warm_kh,
                  r.rbc.discomfort_warm_kh);
    std::snprintf(starts, sizeof(starts), "%lld/%lld",
                  static_cast<long long>(r.mpc.compressor_starts),
                  static_cast<long long>(r.rbc.compressor_starts));
    std::printf(
        "%-9s %-12s %4llu  %6.3f  %-5s %-5s %-5s %-10s %-3s %-7s %-3s %-3s %6.0f %-3s  %s\n",
        r.family.c_str(), r.scenario.c_str(), static_cast<unsigned long long>(r.seed),
        r.mpc.cost_dkk / std::max(r.rbc.cost_dkk, 1e-9), yes(t.cost), yes(t.rooms_cold),
        yes(t.rooms_mean), warm, yes(t.warm), starts, yes(t.starts), yes(t.no_fallback),
        r.mpc.step_ms_p99, yes(t.step_p99), t.missed.c_str());
  }
  std::printf("all targets met in %d of %d runs\n", met, counted);
}

nlohmann::json RunJson(const RunResult& r, const HouseConfig& house) {
  nlohmann::json j = {
      {"family", r.family}, {"scenario", r.scenario}, {"seed", r.seed}, {"wall_s", r.wall_s}};
  if (!r.error.empty()) {
    j["error"] = r.error;
    return j;
  }
  for (const auto& [name, k] :
       {std::pair<const char*, const Kpis*>{"rbc", &r.rbc}, {"mpc", &r.mpc}}) {
    nlohmann::json kj = service::KpisJson(*k, house);
    kj["commanded_starts"] = k->commanded_starts;
    kj["refused_restarts"] = k->refused_restarts;
    kj["step_ms_p99"] = k->step_ms_p99;
    kj["mean_error_k_per_room"] = k->mean_error_k_per_room;
    // The band the discomfort was counted in (the service's comfort_band_k is symmetric).
    kj["comfort_band_k"] = nullptr;
    kj["comfort_band_cold_k"] = k->band_cold_k;
    kj["comfort_band_warm_k"] = k->band_warm_k;
    kj["cold_kh_per_room"] = k->discomfort_cold_kh_per_room;
    kj["warm_kh_per_room"] = k->discomfort_warm_kh_per_room;
    j[name] = kj;
  }
  if (r.fitted) {
    nlohmann::json kj = service::KpisJson(r.mpc_fit, house);
    kj["commanded_starts"] = r.mpc_fit.commanded_starts;
    kj["step_ms_p99"] = r.mpc_fit.step_ms_p99;
    j["mpc_fitted"] = kj;
    j["fit"] = {{"accepted", r.fit_accepted},
                {"reason", r.fit_reason},
                {"single_zone_reason", r.fit_single_zone_reason},
                {"old_total_rms_k", r.fit_old_rms_k},
                {"new_total_rms_k", r.fit_new_rms_k},
                {"wall_s", r.fit_wall_s}};
  }
  j["targets"] = {
      {"cost_ratio", r.mpc.cost_dkk / std::max(r.rbc.cost_dkk, 1e-9)},
      {"cost", Within(r.mpc.cost_dkk, r.rbc.cost_dkk, 0.85)},
      {"mean_zone", Within(r.mpc.discomfort_kh_mean_room, r.rbc.discomfort_kh_mean_room, 0.7)},
      {"worst_zone", Within(r.mpc.discomfort_kh_worst_room, r.rbc.discomfort_kh_worst_room, 1.0)},
      {"starts", r.mpc.compressor_starts <= r.rbc.compressor_starts},
      {"no_fallback", r.mpc.fallback_steps == 0}};
  const RoomTargets t = EvaluateRoomTargets(r, house);
  j["room_targets"] = {
      {"critical_room", t.critical_room >= 0 ? house.rooms[t.critical_room].id : ""},
      {"cost", t.cost},
      {"rooms_cold", t.rooms_cold},
      {"rooms_mean_error", t.rooms_mean},
      {"warm_sum", t.warm},
      {"starts", t.starts},
      {"no_fallback", t.no_fallback},
      {"step_p99", t.step_p99},
      {"missed", t.missed}};
  return j;
}

// Before and after the fit: the MPC on the default house and on the fitted one, against
// the thermostat, per run.
void PrintFitted(const std::vector<RunResult>& runs, const HouseConfig& house) {
  auto room = [&](int i) { return i >= 0 ? house.rooms[static_cast<size_t>(i)].id : "-"; };
  std::printf(
      "\nshadow mode, then the fitted house (MPC default -> fitted; rbc):\n%-12s %4s  %-26s  "
      "%-24s  %-30s  %-30s  %-13s  %-15s  %s\n",
      "scenario", "seed", "cost mpc def -> fit (rbc)", "mean zone cold def->fit",
      "worst cold K h def -> fit (rbc)", "worst zone K h def -> fit (rbc)", "starts d->f(r)",
      "24h RMS old->new", "fit");
  for (const RunResult& r : runs) {
    if (!r.fitted) continue;
    const RoomSplit d = SplitRooms(r.mpc), f = SplitRooms(r.mpc_fit), b = SplitRooms(r.rbc);
    char cost[64], cold[64], worst_cold[64], worst_zone[64], starts[32], rms[32];
    std::snprintf(cost, sizeof(cost), "%.2f -> %.2f (%.2f)", r.mpc.cost_dkk, r.mpc_fit.cost_dkk,
                  r.rbc.cost_dkk);
    std::snprintf(cold, sizeof(cold), "%.2f -> %.2f", d.mean_cold_kh, f.mean_cold_kh);
    std::snprintf(worst_cold, sizeof(worst_cold), "%.2f (%s) -> %.2f (%s) (%.2f)", d.worst_cold_kh,
                  room(d.worst_cold_room).c_str(), f.worst_cold_kh, room(f.worst_cold_room).c_str(),
                  b.worst_cold_kh);
    std::snprintf(worst_zone, sizeof(worst_zone), "%.1f -> %.1f (%.1f)",
                  r.mpc.discomfort_kh_worst_room, r.mpc_fit.discomfort_kh_worst_room,
                  r.rbc.discomfort_kh_worst_room);
    std::snprintf(starts, sizeof(starts), "%lld->%lld(%lld)",
                  static_cast<long long>(r.mpc.compressor_starts),
                  static_cast<long long>(r.mpc_fit.compressor_starts),
                  static_cast<long long>(r.rbc.compressor_starts));
    std::snprintf(rms, sizeof(rms), "%.3f->%.3f", r.fit_old_rms_k, r.fit_new_rms_k);
    std::printf("%-12s %4llu  %-26s  %-24s  %-30s  %-30s  %-13s  %-15s  %s, %.1f s\n",
                r.scenario.c_str(), static_cast<unsigned long long>(r.seed), cost, cold, worst_cold,
                worst_zone, starts, rms, r.fit_accepted ? "accepted" : "rejected", r.fit_wall_s);
  }
}

}  // namespace

int RunCampaign(const HouseConfig& house, const CampaignOptions& o) {
  // Scenarios are built once (file reading) and shared read-only by the workers.
  std::vector<Scenario> scenarios;
  for (const std::string& name : o.scenarios) {
    ScenarioRequest request;
    request.name = name;
    request.days = o.days;
    request.seed = 1;  // measured scenarios do not depend on it
    request.shared_data_dir = o.data_dir;
    StatusOr<Scenario> s = BuildScenario(request, house);
    if (!s.ok()) {
      std::fprintf(stderr, "heatmpc simulate: scenario %s: %s\n", name.c_str(),
                   s.status().message().c_str());
      return s.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
    }
    scenarios.push_back(std::move(s).value());
  }
  std::vector<RunResult> runs;
  for (const std::string& family : o.families) {
    if (family != "uniform" && family != "lognormal") {
      std::fprintf(stderr, "heatmpc simulate: unknown campaign family '%s'\n", family.c_str());
      return 2;
    }
    for (size_t k = 0; k < scenarios.size(); ++k) {
      for (int i = 0; i < o.seeds; ++i) {
        RunResult r;
        r.family = family;
        r.scenario = scenarios[k].name;
        r.scenario_index = k;
        r.seed = o.first_seed + static_cast<uint64_t>(i);
        runs.push_back(r);
      }
    }
  }
  std::fprintf(stderr,
               "campaign: %zu runs (%zu families x %zu periods x %d plant seeds from %llu), "
               "uniform perturbation %.2f, lognormal sigma %.2f with a %.0f s supply lag, "
               "low-load lockout %.0f s, %d workers\n",
               runs.size(), o.families.size(), scenarios.size(), o.seeds,
               static_cast<unsigned long long>(o.first_seed), o.perturbation, o.lognormal_sigma,
               o.lognormal_supply_lag_s, o.low_load_lockout_s, o.jobs);

  std::atomic<size_t> next{0};
  std::mutex print_mutex;
  auto worker = [&] {
    for (size_t i = next++; i < runs.size(); i = next++) {
      RunResult& r = runs[i];
      const Scenario& scenario = scenarios[r.scenario_index];
      const auto start = std::chrono::steady_clock::now();
      StatusOr<ClosedLoopResult> rbc =
          RunOneFull(house, house, scenario, "rbc", o, r.family, r.seed);
      StatusOr<ClosedLoopResult> mpc =
          rbc.ok() ? RunOneFull(house, house, scenario, "mpc", o, r.family, r.seed) : rbc.status();
      if (!rbc.ok() || !mpc.ok()) {
        r.error = (!rbc.ok() ? rbc.status() : mpc.status()).message();
      } else {
        r.rbc = rbc->kpis;
        r.mpc = mpc->kpis;
        if (!o.fit_out_dir.empty()) {
          const std::string prefix = o.fit_out_dir + "/" + r.family + "-" + scenario.name +
                                     "-seed" + std::to_string(r.seed);
          if (!WriteSimulationCsv(prefix + "-rbc.csv", house, *rbc) ||
              !WriteSimulationCsv(prefix + "-mpc.csv", house, *mpc)) {
            r.error = "cannot write the series under " + o.fit_out_dir;
          }
        }
        if (o.fit_days > 0) RunFitted(house, scenario, o, rbc->rows, &r);
      }
      r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::lock_guard<std::mutex> lock(print_mutex);
      std::fprintf(stderr, "  %s %s seed %llu done in %.1f s%s\n", r.family.c_str(),
                   r.scenario.c_str(), static_cast<unsigned long long>(r.seed), r.wall_s,
                   r.error.empty() ? "" : (": " + r.error).c_str());
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, o.jobs); ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();

  bool failed = false;
  std::printf("%-9s %-12s %4s  %8s %8s %6s  %-23s  %-23s  %-30s  %-30s  %5s  %9s  %9s  %4s\n",
              "family", "scenario", "seed", "cost mpc", "cost rbc", "ratio",
              "mean zone cold mpc/rbc", "mean zone warm mpc/rbc", "worst cold mpc/rbc K h (room)",
              "worst zone mpc/rbc K h (room)", "rms", "starts", "low-load", "fb");
  auto room = [&](int i) { return i >= 0 ? house.rooms[static_cast<size_t>(i)].id : "-"; };
  std::map<std::string, Totals> per_scenario;
  Totals all;
  for (const RunResult& r : runs) {
    if (!r.error.empty()) {
      failed = true;
      std::printf("%-9s %-12s %4llu  failed: %s\n", r.family.c_str(), r.scenario.c_str(),
                  static_cast<unsigned long long>(r.seed), r.error.c_str());
      continue;
    }
    const RoomSplit m = SplitRooms(r.mpc), b = SplitRooms(r.rbc);
    char worst_cold[64], worst_zone[64];
    std::snprintf(worst_cold, sizeof(worst_cold), "%.2f (%s) / %.2f (%s)", m.worst_cold_kh,
                  room(m.worst_cold_room).c_str(), b.worst_cold_kh,
                  room(b.worst_cold_room).c_str());
    std::snprintf(worst_zone, sizeof(worst_zone), "%.2f (%s) / %.2f (%s)",
                  r.mpc.discomfort_kh_worst_room, room(r.mpc.worst_room).c_str(),
                  r.rbc.discomfort_kh_worst_room, room(r.rbc.worst_room).c_str());
    std::printf(
        "%-9s %-12s %4llu  %8.2f %8.2f %6.3f  %10.2f / %-10.2f  %10.2f / %-10.2f  %-30s  %-30s  "
        "%.3f  %4lld/%-4lld  %4lld/%-4lld  %4lld\n",
        r.family.c_str(), r.scenario.c_str(), static_cast<unsigned long long>(r.seed),
        r.mpc.cost_dkk, r.rbc.cost_dkk, r.mpc.cost_dkk / std::max(r.rbc.cost_dkk, 1e-9),
        m.mean_cold_kh, b.mean_cold_kh, m.mean_warm_kh, b.mean_warm_kh, worst_cold, worst_zone,
        r.mpc.comfort_rms_mean_k, static_cast<long long>(r.mpc.compressor_starts),
        static_cast<long long>(r.rbc.compressor_starts),
        static_cast<long long>(r.mpc.low_load_stops), static_cast<long long>(r.rbc.low_load_stops),
        static_cast<long long>(r.mpc.fallback_steps));
    Add(r, &per_scenario[r.family + " " + r.scenario]);
    Add(r, &all);
  }
  std::printf("\n");
  for (const auto& [name, totals] : per_scenario) PrintTotals(name, totals);
  PrintTotals("all", all);
  PrintRooms(runs, house, o);
  if (o.fit_days > 0) PrintFitted(runs, house);

  if (!o.json.empty()) {
    nlohmann::json doc = {{"perturbation", o.perturbation},
                          {"perturbation_distribution", "uniform: (1 + f u), u ~ U[-1, 1]"},
                          {"families", o.families},
                          {"lognormal_sigma", o.lognormal_sigma},
                          {"lognormal_supply_lag_s", o.lognormal_supply_lag_s},
                          {"low_load_lockout_s", o.low_load_lockout_s},
                          {"discomfort_band_cold_k", o.band_cold_k},
                          {"discomfort_band_warm_k", o.band_warm_k},
                          {"targets",
                           "per run: cost <= 0.85 x rbc, mean zone discomfort <= 0.7 x rbc, worst "
                           "zone <= rbc, compressor starts <= rbc, no MPC fallback steps"},
                          {"runs", nlohmann::json::array()}};
    for (const RunResult& r : runs) doc["runs"].push_back(RunJson(r, house));
    std::ofstream out(o.json);
    out << doc.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "heatmpc simulate: cannot write %s\n", o.json.c_str());
      return 1;
    }
  }
  return failed ? 1 : 0;
}

}  // namespace heatmpc::cli
