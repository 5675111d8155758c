// heatmpc bench <what>: speed measurements printed as JSON. Each benchmark is its own
// function; this file only dispatches.
#include "server/bench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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
    for (const FieldProblem& p : loaded.problems) {
      std::fprintf(stderr, "  %s: %s\n", p.path.empty() ? "(file)" : p.path.c_str(),
                   p.message.c_str());
    }
    return false;
  }
  *house = std::move(loaded.house);
  return true;
}

void AddBenchCommand(CLI::App* parent, CommandRun* run) {
  CLI::App* bench = parent->add_subcommand("bench", "measure solver and estimator speed");
  bench->require_subcommand(1);
  AddBenchEkf(bench, run);
  AddBenchFlex(bench, run);
  AddBenchComfort(bench, run);
  AddBenchServer(bench, run);
  AddBenchFleet(bench, run);
  AddBenchIdentify(bench, run);
  AddBenchMqtt(bench, run);
  AddBenchPriceForecast(bench, run);
}

}  // namespace heatmpc::cli
