#pragma once
// Shared pieces of the "heatmpc bench" subcommands.

#include <string>
#include <vector>

#include "core/house/house.h"

namespace heatmpc::cli {

struct TimingSummary {
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};
// Order statistics of a sample (nearest-rank percentiles); the sample is copied.
TimingSummary Summarise(std::vector<double> values);

// Loads --house FILE or the default house; prints the problems and returns false on error.
bool LoadHouseForCommand(const std::string& command, const std::string& path, HouseConfig* house);

int RunBenchEkf(int argc, char** argv, int first);
int RunBenchFlex(int argc, char** argv, int first);
int RunBenchComfort(int argc, char** argv, int first);
int RunBenchServer(int argc, char** argv, int first);

}  // namespace heatmpc::cli
