// heatmpc bench comfort: how long one comfort-MPC solve (branch and bound over the valves,
// one exact QP per visited valve vector) takes on seeded random instances of the house;
// --verify also checks every instance against the Ipopt enumeration (minutes each).
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/control/comfort_mpc.h"
#include "core/reference/comfort_instances.h"
#include "core/reference/comfort_reference.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"

namespace heatmpc::cli {

namespace {

struct BenchComfortOptions {
  long long instances = 200;
  long long seed = 1;
  std::string house;
  bool verify = false;
  bool json = false;
};

int RunBenchComfort(const BenchComfortOptions& o) {
  const long long instances = o.instances, seed = o.seed;
  const bool json = o.json, verify = o.verify;
  const std::string house_path = o.house.empty() ? DefaultHouseFile() : o.house;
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

}  // namespace

void AddBenchComfort(CLI::App* bench, CommandRun* run) {
  auto o = std::make_shared<BenchComfortOptions>();
  CLI::App* c = bench->add_subcommand(
      "comfort",
      "comfort MPC solve times on seeded random instances: median, p99, max (ms) "
      "and how many were proven optimal");
  c->add_option("--instances", o->instances, "random instances")
      ->check(CLI::Range(1LL, 1000000LL))
      ->capture_default_str();
  c->add_option("--seed", o->seed, "instance generator seed")->capture_default_str();
  c->add_option("--house", o->house, "house file (default the thesis house)")
      ->check(ReadableFile("house file"));
  c->add_flag("--verify", o->verify,
              "compare each with the exhaustive Ipopt enumeration (minutes per 11-room instance)");
  c->add_flag("--json", o->json, "JSON output");
  c->callback([o, run] { *run = [o] { return RunBenchComfort(*o); }; });
}

}  // namespace heatmpc::cli
