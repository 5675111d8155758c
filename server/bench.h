#pragma once
// Shared pieces of the "heatmpc bench" subcommands.

#include <string>
#include <vector>

#include "core/house/house.h"
#include "server/cli.h"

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

// The benchmarks, each a subcommand of "bench" (server/cli.h).
void AddBenchEkf(CLI::App* bench, CommandRun* run);
void AddBenchFlex(CLI::App* bench, CommandRun* run);
void AddBenchComfort(CLI::App* bench, CommandRun* run);
void AddBenchServer(CLI::App* bench, CommandRun* run);
void AddBenchFleet(CLI::App* bench, CommandRun* run);          // server/bench_fleet.cc
void AddBenchIdentify(CLI::App* bench, CommandRun* run);       // server/identify.cc
void AddBenchMqtt(CLI::App* bench, CommandRun* run);           // server/bench_mqtt.cc
void AddBenchPriceForecast(CLI::App* bench, CommandRun* run);  // server/bench_price_forecast.cc

}  // namespace heatmpc::cli
