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
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"
#include "server/plant_driver.h"

// Last: <resolv.h> (pulled in by httplib) defines _res, which Eigen uses as a name.
#include <httplib.h>

namespace heatmpc::cli {

namespace {

struct BenchServerOptions {
  int port = 8080;
  std::string token;
  long long houses = 100;
  int days = 1;
  long long parallel = 4;
};

int RunBenchServer(const BenchServerOptions& o) {
  const long long port = o.port, houses = o.houses, days = o.days, parallel = o.parallel;
  const std::string token = o.token;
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

}  // namespace

void AddBenchServer(CLI::App* bench, CommandRun* run) {
  auto o = std::make_shared<BenchServerOptions>();
  CLI::App* c =
      bench->add_subcommand("server",
                            "creates houses bench-0..N-1 (the default house file) on a server at "
                            "127.0.0.1:PORT and drives each through D simulated days over HTTP");
  c->add_option("--port", o->port, "the server's port")->check(CLI::Range(1, 65535))->required();
  c->add_option("--token", o->token, "write token")->required();
  c->add_option("--houses", o->houses, "houses")
      ->check(CLI::Range(1LL, 1000000LL))
      ->capture_default_str();
  c->add_option("--days", o->days, "simulated days per house")
      ->check(CLI::Range(1, 60))
      ->capture_default_str();
  c->add_option("--parallel", o->parallel, "houses driven at once")
      ->check(CLI::Range(1LL, 4096LL))
      ->capture_default_str();
  c->callback([o, run] { *run = [o] { return RunBenchServer(*o); }; });
}

}  // namespace heatmpc::cli
