// build/bin/heatmpc: the one executable, with subcommands (server/cli.h).
#include <cstdio>
#include <string>

#include "server/cli.h"
#include "server/commands.h"
#include "server/resources.h"

namespace heatmpc::cli {

std::string DefaultHouseFile() { return HousesDir() + "/bk2020.json"; }

int UsageError(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "heatmpc %s: %s\n(see 'heatmpc %s --help')\n", command.c_str(),
               message.c_str(), command.c_str());
  return 2;
}

CLI::Validator ReadableFile(const char* what) {
  const std::string name = what;
  return CLI::Validator(
      [name](std::string& path) -> std::string {
        std::FILE* f = std::fopen(path.c_str(), "rb");
        if (f == nullptr) return "cannot read " + name + " " + path + ": no such file or no access";
        std::fclose(f);
        return "";
      },
      "FILE");
}

}  // namespace heatmpc::cli

int main(int argc, char** argv) {
  using namespace heatmpc::cli;
  CLI::App app("heatmpc " HEATMPC_VERSION
               ": hierarchical MPC heating controller for heat-pump, underfloor-heated houses");
  app.name("heatmpc");
  app.set_version_flag("--version", "heatmpc " HEATMPC_VERSION);
  app.require_subcommand(1);
  CommandRun run;
  AddServeCommand(&app, &run);
  AddSimulateCommand(&app, &run);
  AddBenchCommand(&app, &run);
  AddIdentifyCommand(&app, &run);
  AddBackupCommands(&app, &run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Name the (sub)command that was being parsed: "heatmpc bench flex: ...".
    std::string who = "heatmpc";
    for (const CLI::App* a = &app; !a->get_subcommands().empty();) {
      a = a->get_subcommands().front();
      who += " " + a->get_name();
    }
    std::fprintf(stderr, "%s: %s\n(see '%s --help')\n", who.c_str(), e.what(), who.c_str());
    return 2;
  }
  return run ? run() : 2;
}
