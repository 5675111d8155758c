// heatmpc simulate --via-http URL: the plant simulator drives a house through a running
// server instead of an in-process controller, so the whole service (validation, storage,
// the clock, ControlLoop) is exercised as a home-automation system would use it.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "server/commands.h"
#include "server/plant_driver.h"

namespace heatmpc::cli {

int SimulateViaHttp(const std::string& url, const std::string& token, const std::string& house_id,
                    const HouseConfig& house, int days, uint64_t seed) {
  // Only plain http://host:port is accepted: the server binds loopback by default.
  const std::string prefix = "http://";
  std::string rest = url.rfind(prefix, 0) == 0 ? url.substr(prefix.size()) : "";
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  const auto colon = rest.rfind(':');
  if (rest.empty() || colon == std::string::npos || colon == 0 || colon + 1 == rest.size()) {
    return UsageError("simulate", "--via-http needs http://HOST:PORT, got '" + url + "'");
  }
  char* end = nullptr;
  const long port = std::strtol(rest.c_str() + colon + 1, &end, 10);
  if (*end != '\0' || port < 1 || port > 65535) {
    return UsageError("simulate", "--via-http: bad port in '" + url + "'");
  }
  if (token.empty()) {
    return UsageError("simulate", "--via-http needs a write token: --token or HEATMPC_TOKEN");
  }
  DriveOptions drive;
  drive.host = rest.substr(0, colon);
  drive.port = static_cast<int>(port);
  drive.token = token;
  drive.house_id = house_id;
  drive.days = days;
  drive.seed = seed;
  drive.verbose = false;
  const DriveResult r = DriveHouseOverHttp(house, drive);
  std::printf(
      "{\"via_http\": \"%s\", \"house\": \"%s\", \"days\": %d, \"slots\": %d, "
      "\"control_steps\": %d, \"wall_s\": %.3f, \"error\": \"%s\"}\n",
      url.c_str(), house_id.c_str(), days, r.slots, r.control_steps, r.wall_s, r.error.c_str());
  if (!r.error.empty()) {
    std::fprintf(stderr, "heatmpc simulate --via-http: %s\n", r.error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace heatmpc::cli
