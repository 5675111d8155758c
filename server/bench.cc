// heatmpc bench <what>: speed measurements printed as JSON. Each benchmark is its own
// function; this file only dispatches.
#include "server/bench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/io/house_file.h"
#include "server/commands.h"

namespace heatmpc::cli {

TimingSummary Summarise(std::vector<double> values) {
  TimingSummary s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  auto rank = [&](double p) {
    size_t index = static_cast<size_t>(std::ceil(p * static_cast<double>(values.size()))) - 1;
    return values[std::min(index, values.size() - 1)];
  };
  s.median = rank(0.5);
  s.p99 = rank(0.99);
  s.max = values.back();
  return s;
}

bool LoadHouseForCommand(const std::string& command, const std::string& path, HouseConfig* house) {
  HouseFileResult loaded = LoadHouseFile(path);
  if (!loaded.ok()) {
    std::fprintf(stderr, "heatmpc %s: house file %s is invalid:\n", command.c_str(), path.c_str());
    for (const HouseProblem& p : loaded.problems) {
      std::fprintf(stderr, "  %s: %s\n", p.path.empty() ? "(file)" : p.path.c_str(),
                   p.message.c_str());
    }
    return false;
  }
  *house = std::move(loaded.house);
  return true;
}

namespace {

struct Bench {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv, int first);
};

const Bench kBenches[] = {
    {"ekf", "EKF (15 min, multi-zone) and KF (60 min, single-zone) step times", RunBenchEkf},
    {"flex", "flex MPC solve times on random instances; --verify against enumeration",
     RunBenchFlex},
    {"comfort", "comfort MPC solve times (valves and supply temperature)", RunBenchComfort},
    {"server", "many houses driven through a running server over HTTP", RunBenchServer},
};

void PrintBenchHelp() {
  std::printf("usage: heatmpc bench <what> [options]\n\nbenchmarks:\n");
  for (const Bench& b : kBenches) std::printf("  %-8s %s\n", b.name, b.summary);
  std::printf("\n'heatmpc bench <what> --help' lists each benchmark's options.\n");
}

}  // namespace

int RunBench(int argc, char** argv, int first) {
  if (first >= argc || std::strcmp(argv[first], "--help") == 0) {
    PrintBenchHelp();
    return first >= argc ? 2 : 0;
  }
  for (const Bench& b : kBenches) {
    if (std::strcmp(argv[first], b.name) == 0) return b.run(argc, argv, first + 1);
  }
  return UsageError("bench", std::string("unknown benchmark '") + argv[first] + "'");
}

}  // namespace heatmpc::cli
