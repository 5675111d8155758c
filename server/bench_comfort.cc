// heatmpc bench comfort: how long one comfort-MPC solve (branch and bound over the valves,
// one exact QP per visited valve vector) takes on seeded random instances of the house;
// --verify also checks every instance against the Ipopt enumeration (minutes each).
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/control/comfort_mpc.h"
#include "core/reference/comfort_instances.h"
#include "core/reference/comfort_reference.h"
#include "server/args.h"
#include "server/bench.h"
#include "server/commands.h"

namespace heatmpc::cli {

int RunBenchComfort(int argc, char** argv, int first) {
  Args args(argc, argv, first, {"json", "help", "verify"});
  if (args.Has("help")) {
    std::printf(
        "usage: heatmpc bench comfort [--instances N] [--seed S] [--house FILE] [--verify]\n"
        "                             [--json]\n"
        "Solves N seeded random comfort-MPC instances (default 200) and prints solve time\n"
        "median, p99 and max in ms and how many were proven optimal. --verify compares each\n"
        "with the exhaustive Ipopt enumeration (about 2-3 minutes per 11-room instance).\n");
    return 0;
  }
  std::string error;
  long long instances = 0, seed = 0;
  if (!args.GetInt("instances", 200, &instances, &error) ||
      !args.GetInt("seed", 1, &seed, &error)) {
    return UsageError("bench comfort", error);
  }
  if (instances < 1 || instances > 1000000) {
    return UsageError("bench comfort", "--instances must be 1..1e6");
  }
  const bool json = args.Has("json"), verify = args.Has("verify");
  const std::string house_path = args.Get("house").value_or(DefaultHouseFile());
  if (!args.parse_error().empty()) return UsageError("bench comfort", args.parse_error());
  if (auto unused = args.Unused(); !unused.empty()) {
    return UsageError("bench comfort", "unknown option " + unused.front());
  }
  HouseConfig house;
  if (!LoadHouseForCommand("bench comfort", house_path, &house)) return 1;
  StatusOr<ComfortMpc> mpc = ComfortMpc::Create(house);
  if (!mpc.ok()) {
    std::fprintf(stderr, "heatmpc bench comfort: %s\n", mpc.status().message().c_str());
    return 1;
  }
  std::vector<double> solve_ms;
  long long proven = 0, matched = 0, qps = 0, nodes = 0;
  double max_relative_gap = 0.0;
  for (long long k = 0; k < instances; ++k) {
    const ComfortMpcInputs in = MakeRandomComfortInputs(*mpc, static_cast<uint64_t>(seed + k));
    StatusOr<ComfortMpcResult> r = mpc->Solve(in);
    if (!r.ok()) {
      std::fprintf(stderr, "heatmpc bench comfort: instance %lld: %s\n", k,
                   r.status().message().c_str());
      return 1;
    }
    solve_ms.push_back(r->solve_time_ms);
    proven += r->proven_optimal() ? 1 : 0;
    qps += r->qps_solved;
    nodes += r->nodes;
    if (verify) {
      StatusOr<ComfortReferenceResult> ref = SolveComfortByIpoptEnumeration(*mpc, in);
      if (!ref.ok()) {
        std::fprintf(stderr, "heatmpc bench comfort: reference failed: %s\n",
                     ref.status().message().c_str());
        return 1;
      }
      const double gap =
          std::abs(r->objective - ref->objective) / std::max(1.0, std::abs(ref->objective));
      max_relative_gap = std::max(max_relative_gap, gap);
      if (gap <= 1e-6) ++matched;
      if (!json) {
        std::printf("instance %lld: ours %.9g, Ipopt enumeration %.9g, relative gap %.2e\n", k,
                    r->objective, ref->objective, gap);
      }
    }
  }
  const TimingSummary t = Summarise(solve_ms);
  const double mean_qps = static_cast<double>(qps) / static_cast<double>(instances);
  const double mean_nodes = static_cast<double>(nodes) / static_cast<double>(instances);
  if (json) {
    std::printf(
        "{\"instances\": %lld, \"rooms\": %d, \"median_ms\": %.3f, \"p99_ms\": %.3f, "
        "\"max_ms\": %.3f, \"proven_optimal\": %lld, \"mean_qps\": %.1f, \"mean_nodes\": %.1f",
        instances, mpc->model().room_count(), t.median, t.p99, t.max, proven, mean_qps, mean_nodes);
    if (verify) {
      std::printf(", \"matched_brute_force\": %lld, \"max_relative_gap\": %.3e", matched,
                  max_relative_gap);
    }
    std::printf("}\n");
  } else {
    std::printf(
        "comfort MPC (%d rooms), %lld instances: median %.2f ms, p99 %.2f ms, max %.2f ms\n",
        mpc->model().room_count(), instances, t.median, t.p99, t.max);
    std::printf("proven optimal %lld/%lld, mean %.0f QPs and %.0f nodes per solve\n", proven,
                instances, mean_qps, mean_nodes);
    if (verify) std::printf("matched the Ipopt enumeration: %lld/%lld\n", matched, instances);
  }
  return 0;
}

}  // namespace heatmpc::cli
