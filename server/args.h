#pragma once
// Minimal command-line parsing for the heatmpc subcommands: "--name value", "--flag" and
// positional words. Unknown options are the subcommand's to reject (see Args::Unused).

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace heatmpc::cli {

class Args {
 public:
  // flags: option names that take no value (e.g. "json", "help").
  Args(int argc, char** argv, int first, const std::set<std::string>& flags);

  bool Has(const std::string& name) const;
  std::optional<std::string> Get(const std::string& name) const;
  // Parses an integer/double option; returns false and sets *error on a bad value.
  bool GetInt(const std::string& name, long long default_value, long long* out,
              std::string* error) const;
  bool GetDouble(const std::string& name, double default_value, double* out,
                 std::string* error) const;
  const std::vector<std::string>& positional() const { return positional_; }
  // Options given but never asked for by name; a subcommand reports them as errors.
  std::vector<std::string> Unused() const;
  const std::string& parse_error() const { return parse_error_; }

 private:
  std::map<std::string, std::string> options_;
  std::vector<std::string> positional_;
  mutable std::set<std::string> asked_;
  std::string parse_error_;
};

}  // namespace heatmpc::cli
