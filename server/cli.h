#pragma once
// The command line of build/bin/heatmpc, parsed with CLI11 (Debian's libcli11-dev): one
// subcommand per job, typed options with ranges and file checks, --help and -h on every
// level, and one error format: "heatmpc <command>: <what is wrong>", exit status 2.
// Each command registers its options and sets *run to its body when it is the one given.

#include <CLI/CLI.hpp>
#include <functional>

namespace heatmpc::cli {

// A subcommand's body, run after parsing succeeded; returns the exit status (0 success,
// 1 failure, 2 usage error).
using CommandRun = std::function<int()>;

void AddServeCommand(CLI::App* parent, CommandRun* run);
void AddSimulateCommand(CLI::App* parent, CommandRun* run);
void AddBenchCommand(CLI::App* parent, CommandRun* run);
void AddIdentifyCommand(CLI::App* parent, CommandRun* run);
void AddBackupCommands(CLI::App* parent, CommandRun* run);  // backup, restore

// CLI11 validators with our messages.
// A file that exists and can be read ("cannot read house file X: no such file").
CLI::Validator ReadableFile(const char* what);

}  // namespace heatmpc::cli
