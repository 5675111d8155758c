#include "server/resources.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace heatmpc::cli {
namespace {

std::string& Override() {
  static std::string dir;
  return dir;
}

std::string ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return ".";
  return exe.parent_path().string();
}

}  // namespace

void SetShareDir(const std::string& dir) { Override() = dir; }

std::string ShareDir() {
  if (!Override().empty()) return Override();
  if (const char* env = std::getenv("HEATMPC_SHARE_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return (std::filesystem::path(ExecutableDir()) / ".." / "share" / "heatmpc")
      .lexically_normal()
      .string();
}

std::string HousesDir() { return ShareDir() + "/houses"; }
std::string WebStaticDir() { return ShareDir() + "/web-static"; }
std::string VendorUplotDir() { return ShareDir() + "/vendor/uplot"; }
std::string ScenarioDataDir() { return ShareDir() + "/data"; }

}  // namespace heatmpc::cli
