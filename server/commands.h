#pragma once
// Shared by the subcommands of build/bin/heatmpc (registered in server/cli.h).

#include <cstdint>
#include <string>

#include "core/house/house.h"

namespace heatmpc::cli {

// simulate --via-http: drives house_id in the server at url from the plant simulator;
// reference_change_probability > 0 adds a reference storm (DriveOptions); start (ISO-8601)
// is the first slot, empty: the slot after the house's newest stored data.
int SimulateViaHttp(const std::string& url, const std::string& token, const std::string& house_id,
                    const HouseConfig& house, int days, uint64_t seed,
                    double reference_change_probability, const std::string& start);

// Path of the default house file: <share>/houses/bk2020.json (server/resources.h).
std::string DefaultHouseFile();

// Prints "heatmpc <command>: <message>" to stderr and returns 2.
int UsageError(const std::string& command, const std::string& message);

}  // namespace heatmpc::cli
