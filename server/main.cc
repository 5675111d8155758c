// build/bin/heatmpc: the one executable, with subcommands.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "server/commands.h"
#include "server/resources.h"

namespace heatmpc::cli {

std::string DefaultHouseFile() { return HousesDir() + "/bk2020.json"; }

int UsageError(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "heatmpc %s: %s\n(see 'heatmpc %s --help')\n", command.c_str(),
               message.c_str(), command.c_str());
  return 2;
}

namespace {

const Command kCommands[] = {
    {"serve", "run the REST server for one or more houses", RunServe},
    {"bench", "measure solver and estimator speed (ekf, ...)", RunBench},
    {"simulate", "closed-loop simulation of a controller on the plant simulator", RunSimulate},
};

void PrintHelp() {
  std::printf(
      "heatmpc %s: hierarchical MPC heating controller for heat-pump, underfloor-heated "
      "houses\n\nusage: heatmpc <command> [options]\n\ncommands:\n",
      HEATMPC_VERSION);
  for (const Command& c : kCommands) std::printf("  %-10s %s\n", c.name, c.summary);
  std::printf("\n'heatmpc <command> --help' describes each command.\n");
}

}  // namespace
}  // namespace heatmpc::cli

int main(int argc, char** argv) {
  using namespace heatmpc::cli;
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    PrintHelp();
    return argc < 2 ? 2 : 0;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::printf("heatmpc %s\n", HEATMPC_VERSION);
    return 0;
  }
  for (const Command& c : kCommands) {
    if (std::strcmp(argv[1], c.name) == 0) return c.run(argc, argv, 2);
  }
  std::fprintf(stderr, "heatmpc: unknown command '%s'\n\n", argv[1]);
  PrintHelp();
  return 2;
}
