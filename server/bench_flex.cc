// heatmpc bench flex: how long one flex MPC solve takes on seeded random winter instances
// (ambient -8..8 C with a daily swing, sun and PV by day, prices with an evening peak,
// random state around the reference and random on/off history). With --verify, short
// horizons are also solved by enumerating every feasible schedule with Ipopt per schedule
// (core/control/flex_reference.h) and the optima compared.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/common/units.h"
#include "core/control/flex_mpc.h"
#include "core/reference/flex_instances.h"
#include "core/reference/flex_reference.h"
#include "server/args.h"
#include "server/bench.h"
#include "server/commands.h"

namespace heatmpc::cli {

int RunBenchFlex(int argc, char** argv, int first) {
  Args args(argc, argv, first, {"json", "help", "verify"});
  if (args.Has("help")) {
    std::printf(
        "usage: heatmpc bench flex [--instances N] [--horizon-h H] [--verify] [--seed S]\n"
        "                          [--budget-ms MS] [--house FILE] [--json]\n"
        "Solves N seeded random flex MPC instances (default 50, horizon 24 h) and prints\n"
        "median, p99 and max solve time in ms and how many were proven optimal. --verify\n"
        "(horizons up to 12 h) also solves each by enumerating every feasible on/off\n"
        "schedule with Ipopt and counts the instances whose optima agree.\n");
    return 0;
  }
  std::string error;
  long long instances = 0, horizon_h = 0, seed = 0;
  double budget_ms = 0.0;
  if (!args.GetInt("instances", 50, &instances, &error) ||
      !args.GetInt("horizon-h", 24, &horizon_h, &error) || !args.GetInt("seed", 1, &seed, &error) ||
      !args.GetDouble("budget-ms", 0.0, &budget_ms, &error)) {
    return UsageError("bench flex", error);
  }
  if (instances < 1 || instances > 100000) {
    return UsageError("bench flex", "--instances must be 1..100000");
  }
  if (horizon_h < 1 || horizon_h > 192)
    return UsageError("bench flex", "--horizon-h must be 1..192");
  const bool json = args.Has("json"), verify = args.Has("verify");
  if (verify && horizon_h > 12) {
    return UsageError("bench flex", "--verify enumerates 2^H schedules: use --horizon-h <= 12");
  }
  const std::string house_path = args.Get("house").value_or(DefaultHouseFile());
  if (!args.parse_error().empty()) return UsageError("bench flex", args.parse_error());
  if (auto unused = args.Unused(); !unused.empty()) {
    return UsageError("bench flex", "unknown option " + unused.front());
  }
  HouseConfig house;
  if (!LoadHouseForCommand("bench flex", house_path, &house)) return 1;
  house.flex_mpc.horizon_steps =
      static_cast<int>(std::lround(horizon_h * kSecondsPerHour / house.flex_mpc.sample_time_s));
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  if (!mpc.ok()) {
    std::fprintf(stderr, "heatmpc bench flex: %s\n", mpc.status().message().c_str());
    return 1;
  }
  std::mt19937_64 rng(static_cast<uint64_t>(seed));
  std::vector<double> ms, nodes;
  long long proven = 0, matched = 0;
  double worst_gap_dkk = 0.0, reference_ms = 0.0;
  for (long long i = 0; i < instances; ++i) {
    const FlexMpcInput in = RandomFlexInstance(house.flex_mpc.horizon_steps, rng);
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
      // Ipopt's own tolerance (SOLVERS.md) dominates: relative 1e-5.
      if (std::abs(gap) <= 1e-5 * std::max(1.0, std::abs(ref->objective_dkk))) ++matched;
    }
  }
  const TimingSummary t = Summarise(ms), n = Summarise(nodes);
  if (json) {
    std::printf(
        "{\"instances\": %lld, \"horizon_h\": %lld, \"seed\": %lld, \"median_ms\": %.3f, "
        "\"p99_ms\": %.3f, \"max_ms\": %.3f, \"proven_optimal\": %lld, \"median_nodes\": %.0f, "
        "\"max_nodes\": %.0f",
        instances, horizon_h, seed, t.median, t.p99, t.max, proven, n.median, n.max);
    if (verify) {
      std::printf(
          ", \"matched_enumeration\": %lld, \"max_abs_difference_dkk\": %.3g, "
          "\"enumeration_ms_per_instance\": %.1f",
          matched, worst_gap_dkk, reference_ms / instances);
    }
    std::printf("}\n");
  } else {
    std::printf(
        "flex MPC, %lld instances, %lld h: median %.2f ms, p99 %.2f ms, max %.2f ms; "
        "%lld proven optimal; nodes median %.0f, max %.0f\n",
        instances, horizon_h, t.median, t.p99, t.max, proven, n.median, n.max);
    if (verify) {
      std::printf("enumeration with Ipopt: %lld of %lld equal (max |difference| %.3g DKK)\n",
                  matched, instances, worst_gap_dkk);
    }
  }
  return 0;
}

}  // namespace heatmpc::cli
