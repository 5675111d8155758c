// heatmpc bench server: many houses through one running server, each driven by the plant
// simulator over HTTP (server/plant_driver.h); prints the total wall time as JSON.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "core/io/house_file.h"
#include "server/args.h"
#include "server/bench.h"
#include "server/commands.h"
#include "server/plant_driver.h"

// Last: <resolv.h> (pulled in by httplib) defines _res, which Eigen uses as a name.
#include <httplib.h>

namespace heatmpc::cli {

int RunBenchServer(int argc, char** argv, int first) {
  Args args(argc, argv, first, {"help"});
  if (args.Has("help")) {
    std::printf(
        "usage: heatmpc bench server --port P --token T [--houses 100] [--days 1] [--parallel 4]\n"
        "Creates houses bench-0..N-1 (the default house file) on a server at 127.0.0.1:P and\n"
        "drives each through D simulated days from the plant simulator over HTTP.\n");
    return 0;
  }
  long long port = 0, houses = 0, days = 0, parallel = 0;
  std::string error;
  if (!args.GetInt("port", 8080, &port, &error) || !args.GetInt("houses", 100, &houses, &error) ||
      !args.GetInt("days", 1, &days, &error) || !args.GetInt("parallel", 4, &parallel, &error)) {
    return UsageError("bench server", error);
  }
  const std::string token = args.Get("token").value_or("");
  if (!args.Unused().empty())
    return UsageError("bench server", "unknown option --" + args.Unused()[0]);
  HouseConfig house;
  if (!LoadHouseForCommand("bench server", DefaultHouseFile(), &house)) return 1;
  httplib::Client client("127.0.0.1", static_cast<int>(port));
  const httplib::Headers headers = {{"Authorization", "Bearer " + token}};
  const auto start = std::chrono::steady_clock::now();
  for (long long i = 0; i < houses; ++i) {
    HouseConfig h = house;
    h.id = "bench-" + std::to_string(i);
    auto res = client.Post("/api/v1/houses", headers, HouseToJson(h), "application/json");
    if (!res || (res->status != 201 && res->status != 409)) {
      std::fprintf(stderr, "creating %s failed\n", h.id.c_str());
      return 1;
    }
  }
  std::atomic<long long> next{0};
  std::atomic<long long> steps{0}, failures{0};
  std::mutex error_mutex;
  std::string first_error;
  std::vector<std::thread> threads;
  for (long long t = 0; t < parallel; ++t) {
    threads.emplace_back([&] {
      for (long long i; (i = next++) < houses;) {
        HouseConfig h = house;
        h.id = "bench-" + std::to_string(i);
        DriveOptions o;
        o.port = static_cast<int>(port);
        o.token = token;
        o.house_id = h.id;
        o.days = static_cast<int>(days);
        o.seed = static_cast<uint64_t>(i + 1);
        DriveResult r = DriveHouseOverHttp(h, o);
        steps += r.control_steps;
        if (!r.error.empty()) {
          ++failures;
          std::lock_guard<std::mutex> lock(error_mutex);
          if (first_error.empty()) first_error = r.error;
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%s\n", nlohmann::json{{"houses", houses},
                                     {"days", days},
                                     {"parallel_clients", parallel},
                                     {"control_steps", steps.load()},
                                     {"failed_houses", failures.load()},
                                     {"first_error", first_error},
                                     {"wall_s", wall_s},
                                     {"steps_per_s", steps.load() / wall_s}}
                          .dump(2)
                          .c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace heatmpc::cli
