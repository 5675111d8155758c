#include "server/args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace heatmpc::cli {

Args::Args(int argc, char** argv, int first, const std::set<std::string>& flags) {
  for (int i = first; i < argc; ++i) {
    std::string word = argv[i];
    if (word.rfind("--", 0) != 0 || word.size() == 2) {
      positional_.push_back(word);
      continue;
    }
    std::string name = word.substr(2);
    if (auto eq = name.find('='); eq != std::string::npos) {
      options_[name.substr(0, eq)] = name.substr(eq + 1);
    } else if (flags.count(name)) {
      options_[name] = "";
    } else if (i + 1 < argc) {
      options_[name] = argv[++i];
    } else {
      parse_error_ = "option --" + name + " needs a value";
    }
  }
}

bool Args::Has(const std::string& name) const {
  asked_.insert(name);
  return options_.count(name) > 0;
}

std::optional<std::string> Args::Get(const std::string& name) const {
  asked_.insert(name);
  auto it = options_.find(name);
  if (it == options_.end()) return std::nullopt;
  return it->second;
}

bool Args::GetInt(const std::string& name, long long default_value, long long* out,
                  std::string* error) const {
  std::optional<std::string> text = Get(name);
  if (!text) {
    *out = default_value;
    return true;
  }
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(text->c_str(), &end, 10);
  if (text->empty() || *end != '\0' || errno != 0) {
    *error = "--" + name + " must be an integer, got '" + *text + "'";
    return false;
  }
  *out = v;
  return true;
}

bool Args::GetDouble(const std::string& name, double default_value, double* out,
                     std::string* error) const {
  std::optional<std::string> text = Get(name);
  if (!text) {
    *out = default_value;
    return true;
  }
  char* end = nullptr;
  double v = std::strtod(text->c_str(), &end);
  if (text->empty() || *end != '\0' || !std::isfinite(v)) {
    *error = "--" + name + " must be a number, got '" + *text + "'";
    return false;
  }
  *out = v;
  return true;
}

std::vector<std::string> Args::Unused() const {
  std::vector<std::string> unused;
  for (const auto& [name, value] : options_) {
    if (!asked_.count(name)) unused.push_back("--" + name);
  }
  return unused;
}

}  // namespace heatmpc::cli
