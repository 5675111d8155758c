// heatmpc serve: the REST server (API.md) for one or more houses, optionally with a demo
// plant simulation feeding it (docs/service.md).
#include <arpa/inet.h>
#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <thread>

#include "api/routes.h"
#include "core/common/time.h"
#include "core/io/house_file.h"
#include "db/store.h"
#include "server/args.h"
#include "server/bench.h"
#include "server/commands.h"
#include "server/http_adapter.h"
#include "server/listen_backlog.h"
#include "server/plant_driver.h"
#include "server/resources.h"
#include "server/token.h"
#include "service/control_engine.h"
#include "service/service.h"

// Last: <resolv.h> (pulled in by httplib) defines _res, which Eigen uses as a name.
#include <httplib.h>

namespace heatmpc::cli {
namespace {

constexpr const char* kCommand = "serve";

void PrintServeHelp() {
  std::printf(
      "usage: heatmpc serve [--listen 127.0.0.1:8080] [--data-dir DIR] [--house FILE ...]\n"
      "                     [--demo] [--allow-remote] [options]\n\n"
      "Runs the REST server (API.md; OpenAPI at /openapi.json, dashboard at /).\n"
      "  --listen HOST:PORT   address (default 127.0.0.1:8080); a non-loopback host needs\n"
      "                       --allow-remote\n"
      "  --data-dir DIR       database (DIR/heatmpc.sqlite) and token (default ./data)\n"
      "  --house FILE         serve this house file (repeatable; default houses/bk2020.json)\n"
      "  --demo               also drive the first house from the plant simulator in\n"
      "                       accelerated time (docs/service.md, 'Demo')\n"
      "  --demo-slot-s S      wall seconds per simulated 15 minutes in the demo (default 0.5)\n"
      "  --read-token-file F  require this token (or the write token) for reads too\n"
      "  --max-body-bytes N   request body limit (default 1048576; larger is 413)\n"
      "  --max-samples N      samples per measurements request (default 1000; more is 413)\n"
      "  --http-threads N     HTTP worker threads, one per open connection (default 32)\n"
      "  --step-workers N     control-step threads (default 2)\n"
      "  --timeout-s S        read/write timeout per connection (default 5)\n"
      "  --log-format F       human (default) or json (JSON lines)\n"
      "  --log-level L        debug, info (default), warn, error\n"
      "  --web-static DIR     dashboard folder (default <share>/web-static)\n"
      "Writes need 'Authorization: Bearer <token>': HEATMPC_TOKEN, or DIR/token (created on\n"
      "first start, mode 0600). SIGTERM or SIGINT stops gracefully.\n");
}

bool json_logs = false;

std::string JsonEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
    } else {
      out += c;
    }
  }
  return out;
}

// Messages go through here so JSON-lines logs stay valid JSON.
std::string Msg(const std::string& text) { return json_logs ? JsonEscape(text) : text; }

bool IsLoopback(const std::string& host) {
  if (host == "localhost") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return false;
}

std::vector<std::string> RepeatedOption(int argc, char** argv, int first, const char* name) {
  std::vector<std::string> values;
  const std::string flag = std::string("--") + name;
  for (int i = first; i < argc; ++i) {
    if (flag == argv[i] && i + 1 < argc)
      values.push_back(argv[++i]);
    else if (std::strncmp(argv[i], (flag + "=").c_str(), flag.size() + 1) == 0) {
      values.push_back(argv[i] + flag.size() + 1);
    }
  }
  return values;
}

}  // namespace

int RunServe(int argc, char** argv, int first) {
  Args args(argc, argv, first, {"help", "demo", "allow-remote"});
  if (!args.parse_error().empty()) return UsageError(kCommand, args.parse_error());
  if (args.Has("help")) {
    PrintServeHelp();
    return 0;
  }
  const std::string listen = args.Get("listen").value_or("127.0.0.1:8080");
  const std::string data_dir = args.Get("data-dir").value_or("data");
  std::vector<std::string> house_files = RepeatedOption(argc, argv, first, "house");
  args.Has("house");
  const bool demo = args.Has("demo");
  const bool allow_remote = args.Has("allow-remote");
  const std::string log_format = args.Get("log-format").value_or("human");
  const std::string log_level = args.Get("log-level").value_or("info");
  const std::string web_static = args.Get("web-static").value_or(WebStaticDir());
  const auto read_token_file = args.Get("read-token-file");
  long long max_body = 0, max_samples = 0, http_threads = 0, step_workers = 0, timeout_s = 0;
  double demo_slot_s = 0.0;
  std::string error;
  if (!args.GetInt("max-body-bytes", 1 << 20, &max_body, &error) ||
      !args.GetInt("max-samples", 1000, &max_samples, &error) ||
      !args.GetInt("http-threads", 32, &http_threads, &error) ||
      !args.GetInt("step-workers", 2, &step_workers, &error) ||
      !args.GetInt("timeout-s", 5, &timeout_s, &error) ||
      !args.GetDouble("demo-slot-s", 0.5, &demo_slot_s, &error)) {
    return UsageError(kCommand, error);
  }
  if (!args.Unused().empty()) return UsageError(kCommand, "unknown option --" + args.Unused()[0]);
  if (!args.positional().empty())
    return UsageError(kCommand, "unexpected '" + args.positional()[0] + "'");
  if (log_format != "human" && log_format != "json") {
    return UsageError(kCommand, "--log-format must be human or json");
  }
  if (http_threads < 1 || timeout_s < 1)
    return UsageError(kCommand, "threads and timeouts must be >= 1");
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos) return UsageError(kCommand, "--listen needs HOST:PORT");
  std::string host = listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  const int port = std::atoi(listen.substr(colon + 1).c_str());
  if (port < 0 || port > 65535) return UsageError(kCommand, "bad port in --listen");
  if (!IsLoopback(host) && !allow_remote) {
    return UsageError(kCommand, "refusing to listen on non-loopback '" + host +
                                    "' without --allow-remote (the API would be on the network)");
  }

  // Signals are taken by one thread with sigwait; every other thread (the step workers,
  // the HTTP pool) inherits this mask, so it must be set before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  json_logs = log_format == "json";
  if (json_logs) {
    spdlog::set_pattern(R"({"time":"%Y-%m-%dT%H:%M:%S.%eZ","level":"%l","message":"%v"})",
                        spdlog::pattern_time_type::utc);
  } else {
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %^%l%$ %v", spdlog::pattern_time_type::utc);
  }
  spdlog::set_level(spdlog::level::from_str(log_level));

  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) {
    spdlog::error(Msg("cannot create data folder " + data_dir + ": " + ec.message()));
    return 1;
  }
  auto token = LoadOrCreateToken(data_dir);
  if (!token.ok()) {
    spdlog::error(Msg(token.status().message()));
    return 1;
  }
  if (token->created) {
    spdlog::info(Msg("created a write token in " + token->origin + " (mode 0600)"));
  } else {
    spdlog::info(Msg("write token from " + token->origin));
  }

  service::ServiceOptions options;
  api::ApiOptions api_options;
  api_options.max_body_bytes = static_cast<size_t>(max_body);
  options.max_samples_per_request = static_cast<size_t>(max_samples);
  options.step_workers = static_cast<int>(step_workers);
  api_options.write_token = token->token;
  api_options.web_static_dir = web_static;
  api_options.vendor_uplot_dir = VendorUplotDir();
  options.version = HEATMPC_VERSION;
  options.now_s = [] { return static_cast<int64_t>(std::time(nullptr)); };
  options.log_error = [](const std::string& message) { spdlog::error(Msg(message)); };
  if (read_token_file) {
    auto read_token = ReadTokenFile(*read_token_file);
    if (!read_token.ok()) {
      spdlog::error(Msg(read_token.status().message()));
      return 1;
    }
    api_options.read_token = *read_token;
  }
  for (const std::string& invalid : {options.Validate(), api_options.Validate()}) {
    if (!invalid.empty()) return UsageError(kCommand, invalid);
  }
  const std::string db_path = data_dir + "/heatmpc.sqlite";
  auto store = db::Store::Open(db_path);
  if (!store.ok()) {
    spdlog::error(Msg(store.status().message()));
    return 1;
  }
  service::Service service(options, std::move(store).value(),
                           service::MakeControlLoopEngineFactory(ControlLoopOptions{}));
  if (Status s = service.LoadStoredHouses(); !s.ok()) {
    spdlog::error(Msg("restoring stored houses: " + s.message()));
    return 1;
  }
  if (house_files.empty() && service.Houses().empty()) house_files.push_back(DefaultHouseFile());
  std::string demo_house_id;
  for (const std::string& file : house_files) {
    HouseConfig house;
    if (!LoadHouseForCommand(kCommand, file, &house)) return 1;
    const bool known = service.Find(house.id) != nullptr;
    if (Status s = service.AddHouse(house, HouseToJson(house)); !s.ok()) {
      spdlog::error(Msg("house " + file + ": " + s.message()));
      return 1;
    }
    if (known) {
      spdlog::warn(Msg("house '" + house.id +
                       "' is already stored; serving the stored house file, not " + file));
    }
    if (demo_house_id.empty()) demo_house_id = house.id;
  }
  if (demo_house_id.empty()) demo_house_id = service.Houses().front()->house().id;
  for (const auto& h : service.Houses()) {
    auto snapshot = h->snapshot();
    spdlog::info(
        Msg("house '" + h->house().id + "' (" + std::to_string(h->house().rooms.size()) +
            " rooms), last step " +
            (snapshot->last_step_s ? FormatTime(snapshot->last_step_s) : std::string("none"))));
  }

  auto router = api::BuildRouter(&service, api_options);
  httplib::Server server;
  HttpOptions http;
  http.threads = static_cast<int>(http_threads);
  http.read_timeout_s = static_cast<int>(timeout_s);
  http.write_timeout_s = static_cast<int>(timeout_s);
  http.max_body_bytes = api_options.max_body_bytes;
  BindRouter(&server, router.get(), http,
             [](const std::string& method, const std::string& path, int status, double ms) {
               spdlog::debug(Msg(method + " " + path + " " + std::to_string(status) + " " +
                                 std::to_string(ms) + " ms"));
             });

  const int bound_port =
      port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, port) ? port : -1);
  if (bound_port < 0) {
    spdlog::error(Msg("cannot listen on " + listen));
    return 1;
  }
  if (WidenListenBacklog(bound_port, SOMAXCONN) == 0) {
    spdlog::warn(Msg("could not widen the listen backlog; bursts of new connections may wait"));
  }
  spdlog::info(Msg("listening on http://" + host + ":" + std::to_string(bound_port) + " (data " +
                   db_path + ")"));
  std::atomic<bool> stopping{false};
  std::thread signal_thread([&] {
    int signal_number = 0;
    sigwait(&signals, &signal_number);
    if (!stopping.exchange(true)) {
      spdlog::info(Msg(std::string("received ") + strsignal(signal_number) +
                       ": finishing in-flight requests"));
    }
    server.stop();
  });
  std::thread demo_thread;
  if (demo) {
    auto house = service.Find(demo_house_id);
    DriveOptions drive;
    drive.host = host == "0.0.0.0" ? "127.0.0.1" : host;
    drive.port = bound_port;
    drive.token = token->token;
    drive.house_id = demo_house_id;
    drive.days = 365;
    drive.wall_s_per_slot = demo_slot_s;
    drive.stop = &stopping;
    drive.verbose = true;
    auto snapshot = house->snapshot();
    const int64_t resume_s = std::max(snapshot->last_step_s, snapshot->last_measurement_s);
    drive.start_time_s = resume_s > 0 ? resume_s - resume_s % 900 + 900 : 1609459200 + 3 * 86400;
    spdlog::info(Msg("demo: driving house '" + demo_house_id + "' from the plant simulator from " +
                     FormatTime(drive.start_time_s) + ", " + std::to_string(demo_slot_s) +
                     " s per 15-minute slot (plus solve time)"));
    const HouseConfig config = house->house();
    demo_thread = std::thread([config, drive] {
      // The demo is a client of the server; its failure must not end the server.
      try {
        DriveResult r = DriveHouseOverHttp(config, drive);
        if (!r.error.empty()) spdlog::error(Msg("demo stopped: " + r.error));
      } catch (const std::exception& e) {
        spdlog::error(Msg(std::string("demo stopped: ") + e.what()));
      }
    });
  }
  const bool listened = server.listen_after_bind();
  stopping = true;
  if (demo_thread.joinable()) demo_thread.join();
  pthread_kill(signal_thread.native_handle(), SIGTERM);
  signal_thread.join();
  spdlog::info(Msg("stopped; every acknowledged write is committed"));
  return listened ? 0 : 1;
}

}  // namespace heatmpc::cli
