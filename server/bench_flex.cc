// heatmpc bench flex: how long one flex MPC solve takes on seeded random winter instances
// (ambient -8..8 C with a daily swing, sun and PV by day, prices with an evening peak,
// random state around the reference and random on/off history). With --verify, short
// horizons are also solved by enumerating every feasible schedule with Ipopt per schedule
// (core/control/flex_reference.h) and the optima compared. With --lock-windows and
// --power-cap-w the instances carry grid limits (docs/flex-mpc.md, "Grid limits"): lock
// windows at random hours of each day (the same for every run of a seed) and a cap on the
// heat pump's electric power over the whole horizon.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/common/units.h"
#include "core/control/flex_mpc.h"
#include "core/control/room_plan_mpc.h"
#include "core/reference/flex_instances.h"
#include "core/reference/flex_reference.h"
#include "core/reference/room_plan_reference.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"

namespace heatmpc::cli {

namespace {

struct BenchFlexOptions {
  long long instances = 50;
  long long horizon_h = 24;
  long long seed = 1;
  double budget_ms = 0.0;
  std::string house;
  bool verify = false;
  bool json = false;
  long long lock_windows = 0;  // per day
  double lock_duration_h = 2.0;
  double power_cap_w = 0.0;  // 0: none
  bool per_room = false;     // the per-room upper layer instead of the flex MPC
};

// The per-room plan's input for a random flex instance: every room and floor at the
// instance's single-zone state plus its own offset (uniform +-0.8 K), the references the
// instance's, per room.
RoomPlanInput RoomPlanInstance(const HouseConfig& house, const FlexMpcInput& flex,
                               std::mt19937_64& rng) {
  const int n = static_cast<int>(house.rooms.size());
  const int h = static_cast<int>(flex.reference_k.size());
  std::uniform_real_distribution<double> offset_k(-0.8, 0.8);
  RoomPlanInput in;
  in.flex = flex;
  in.multizone_state_k.resize(2 * n);
  for (int i = 0; i < n; ++i) {
    in.multizone_state_k(i) = flex.state_k(0) + offset_k(rng);
    in.multizone_state_k(n + i) = flex.state_k(1) + offset_k(rng);
  }
  in.room_reference_k.resize(n, h);
  for (int j = 0; j < h; ++j) in.room_reference_k.col(j).setConstant(flex.reference_k[j]);
  return in;
}

// n lock windows of duration_steps per day of the horizon at random, non-overlapping
// starts, none before first_step (a lock right at the start could cut a run the history
// holds on, which the control loop cuts before it asks; the bench leaves such runs alone).
std::vector<bool> RandomLockSteps(int horizon, int steps_per_day, int n, int duration_steps,
                                  int first_step, std::mt19937_64& rng) {
  std::vector<bool> locked(horizon, false);
  if (n <= 0) return locked;
  for (int day = 0; day * steps_per_day < horizon; ++day) {
    const int slots = steps_per_day / std::max(duration_steps, 1);
    std::vector<int> slot(slots);
    for (int k = 0; k < slots; ++k) slot[k] = k;
    std::shuffle(slot.begin(), slot.end(), rng);
    for (int k = 0; k < n && k < slots; ++k) {
      const int start = day * steps_per_day + slot[k] * duration_steps;
      for (int j = std::max(start, first_step); j < start + duration_steps && j < horizon; ++j) {
        locked[j] = true;
      }
    }
  }
  return locked;
}

int RunBenchFlex(const BenchFlexOptions& o) {
  const long long instances = o.instances, horizon_h = o.horizon_h, seed = o.seed;
  const double budget_ms = o.budget_ms;
  const bool json = o.json, verify = o.verify;
  if (verify && horizon_h > 12) {
    return UsageError("bench flex", "--verify enumerates 2^H schedules: use --horizon-h <= 12");
  }
  const std::string house_path = o.house.empty() ? DefaultHouseFile() : o.house;
  HouseConfig house;
  if (!LoadHouseForCommand("bench flex", house_path, &house)) return 1;
  house.flex_mpc.horizon_steps =
      static_cast<int>(std::lround(horizon_h * kSecondsPerHour / house.flex_mpc.sample_time_s));
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  StatusOr<RoomPlanMpc> per_room = RoomPlanMpc::Create(house);
  if (!per_room.ok()) {
    std::fprintf(stderr, "heatmpc bench flex: %s\n", per_room.status().message().c_str());
    return 1;
  }
  if (!mpc.ok()) {
    std::fprintf(stderr, "heatmpc bench flex: %s\n", mpc.status().message().c_str());
    return 1;
  }
  std::mt19937_64 rng(static_cast<uint64_t>(seed));
  // A generator of its own for the grid limits, so the instances stay those without them.
  std::mt19937_64 limits_rng(static_cast<uint64_t>(seed) * 7919 + 1);
  std::mt19937_64 room_rng(static_cast<uint64_t>(seed) * 104729 + 3);  // per-room offsets
  const int horizon = house.flex_mpc.horizon_steps;
  const double step_s = house.flex_mpc.sample_time_s;
  const int steps_per_day = static_cast<int>(std::lround(86400.0 / step_s));
  const int lock_steps =
      std::max(1, static_cast<int>(std::lround(o.lock_duration_h * 3600.0 / step_s)));
  const int first_lock_step = static_cast<int>(std::ceil(house.heat_pump.min_on_time_s / step_s));
  std::vector<double> ms, nodes;
  long long proven = 0, matched = 0, locked_steps = 0;
  double worst_gap_dkk = 0.0, reference_ms = 0.0;
  for (long long i = 0; i < instances; ++i) {
    FlexMpcInput in = RandomFlexInstance(horizon, rng);
    if (o.lock_windows > 0) {
      in.heat_pump_locked =
          RandomLockSteps(horizon, steps_per_day, static_cast<int>(o.lock_windows), lock_steps,
                          first_lock_step, limits_rng);
      locked_steps += std::count(in.heat_pump_locked.begin(), in.heat_pump_locked.end(), true);
    }
    if (o.power_cap_w > 0.0) in.electric_power_max_w.assign(horizon, o.power_cap_w);
    if (o.per_room) {
      const RoomPlanInput room_in = RoomPlanInstance(house, in, room_rng);
      StatusOr<RoomPlanResult> r = per_room->Solve(room_in, {.time_budget_ms = budget_ms});
      if (!r.ok()) {
        std::fprintf(stderr, "heatmpc bench flex: %s\n", r.status().message().c_str());
        return 1;
      }
      ms.push_back(r->plan.solve_time_ms);
      nodes.push_back(r->plan.nodes);
      proven += r->plan.proven_optimal();
      if (verify) {
        StatusOr<RoomPlanReferenceResult> ref = SolveRoomPlanByEnumeration(*per_room, room_in);
        if (!ref.ok()) {
          std::fprintf(stderr, "heatmpc bench flex: reference: %s\n",
                       ref.status().message().c_str());
          return 1;
        }
        reference_ms += ref->solve_time_ms;
        const double gap = r->plan.objective_dkk - ref->objective_dkk;
        worst_gap_dkk = std::max(worst_gap_dkk, std::abs(gap));
        if (std::abs(gap) <= 1e-5 * std::max(1.0, std::abs(ref->objective_dkk)) + 1e-4) ++matched;
      }
      continue;
    }
    StatusOr<FlexMpcResult> r = mpc->Solve(in, {.time_budget_ms = budget_ms});
    if (!r.ok()) {
      std::fprintf(stderr, "heatmpc bench flex: %s\n", r.status().message().c_str());
      return 1;
    }
    ms.push_back(r->solve_time_ms);
    nodes.push_back(r->nodes);
    proven += r->proven_optimal();
    if (verify) {
      StatusOr<FlexReferenceResult> ref = SolveFlexByEnumeration(house, in);
      if (!ref.ok()) {
        std::fprintf(stderr, "heatmpc bench flex: reference: %s\n", ref.status().message().c_str());
        return 1;
      }
      reference_ms += ref->solve_time_ms;
      const double gap = r->objective_dkk - ref->objective_dkk;
      worst_gap_dkk = std::max(worst_gap_dkk, std::abs(gap));
      // Ipopt's own tolerance (docs/solvers.md) dominates: relative 1e-5.
      if (std::abs(gap) <= 1e-5 * std::max(1.0, std::abs(ref->objective_dkk))) ++matched;
    }
  }
  const TimingSummary t = Summarise(ms), n = Summarise(nodes);
  if (json) {
    std::printf(
        "{\"instances\": %lld, \"horizon_h\": %lld, \"seed\": %lld, \"median_ms\": %.3f, "
        "\"p99_ms\": %.3f, \"max_ms\": %.3f, \"proven_optimal\": %lld, \"median_nodes\": %.0f, "
        "\"max_nodes\": %.0f, \"lock_windows_per_day\": %lld, \"lock_duration_h\": %.2f, "
        "\"locked_steps_per_instance\": %.2f, \"power_cap_w\": %.0f, \"planner\": \"%s\"",
        instances, horizon_h, seed, t.median, t.p99, t.max, proven, n.median, n.max, o.lock_windows,
        o.lock_duration_h, static_cast<double>(locked_steps) / instances, o.power_cap_w,
        o.per_room ? "room_plan" : "flex_mpc");
    if (verify) {
      std::printf(
          ", \"matched_enumeration\": %lld, \"max_abs_difference_dkk\": %.3g, "
          "\"enumeration_ms_per_instance\": %.1f",
          matched, worst_gap_dkk, reference_ms / instances);
    }
    std::printf("}\n");
  } else {
    std::printf(
        "%s, %lld instances, %lld h: median %.2f ms, p99 %.2f ms, max %.2f ms; "
        "%lld proven optimal; nodes median %.0f, max %.0f\n",
        o.per_room ? "per-room plan" : "flex MPC", instances, horizon_h, t.median, t.p99, t.max,
        proven, n.median, n.max);
    if (o.lock_windows > 0 || o.power_cap_w > 0.0) {
      std::printf(
          "grid limits: %lld lock window(s) of %.2f h a day (%.1f locked steps per "
          "instance), cap %s\n",
          o.lock_windows, o.lock_duration_h, static_cast<double>(locked_steps) / instances,
          o.power_cap_w > 0.0 ? (std::to_string(std::lround(o.power_cap_w)) + " W").c_str()
                              : "none");
    }
    if (verify) {
      std::printf("enumeration with Ipopt: %lld of %lld equal (max |difference| %.3g DKK)\n",
                  matched, instances, worst_gap_dkk);
    }
  }
  return 0;
}

}  // namespace

void AddBenchFlex(CLI::App* bench, CommandRun* run) {
  auto o = std::make_shared<BenchFlexOptions>();
  CLI::App* c = bench->add_subcommand(
      "flex",
      "flex MPC solve times on seeded random instances: median, p99, max (ms) and how "
      "many were proven optimal");
  c->add_option("--instances", o->instances, "random instances")
      ->check(CLI::Range(1LL, 100000LL))
      ->capture_default_str();
  c->add_option("--horizon-h", o->horizon_h, "plan horizon, h")
      ->check(CLI::Range(1LL, 192LL))
      ->capture_default_str();
  c->add_option("--seed", o->seed, "instance generator seed")->capture_default_str();
  c->add_option("--budget-ms", o->budget_ms, "time budget per solve, ms (0: the house file's)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--house", o->house, "house file (default the thesis house)")
      ->check(ReadableFile("house file"));
  c->add_flag("--verify", o->verify,
              "also enumerate every feasible schedule with Ipopt (horizons up to 12 h) and "
              "count the instances whose optima agree");
  c->add_option("--lock-windows", o->lock_windows,
                "grid lock windows per day at random hours (the heat pump off; 0: none)")
      ->check(CLI::Range(0LL, 12LL))
      ->capture_default_str();
  c->add_option("--lock-duration-h", o->lock_duration_h, "length of each lock window, h")
      ->check(CLI::Range(0.25, 12.0))
      ->capture_default_str();
  c->add_option("--power-cap-w", o->power_cap_w,
                "cap on the heat pump's electric power over the whole horizon, W (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_flag("--per-room", o->per_room,
              "the per-room upper layer (flex_mpc.upper_layer per_room) on the same instances, "
              "every room and floor at its own random offset from the instance's state");
  c->add_flag("--json", o->json, "JSON output");
  c->callback([o, run] { *run = [o] { return RunBenchFlex(*o); }; });
}

}  // namespace heatmpc::cli
