// heatmpc serve: the REST server (docs/api.md) for one or more houses, optionally with a demo
// plant simulation feeding it (docs/service.md).
#include <arpa/inet.h>
#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "api/routes.h"
#include "core/common/time.h"
#include "core/io/house_file.h"
#include "db/store.h"
#include "server/automation_adapters.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"
#include "server/data_dir_lock.h"
#include "server/http_adapter.h"
#include "server/listen_backlog.h"
#include "server/plant_driver.h"
#include "server/resources.h"
#include "server/token.h"
#include "service/automation.h"
#include "service/control_engine.h"
#include "service/service.h"

// Last: <resolv.h> (pulled in by httplib) defines _res, which Eigen uses as a name.
#include <httplib.h>

namespace heatmpc::cli {
namespace {

constexpr const char* kCommand = "serve";

// Everything `heatmpc serve` takes from its command line.
struct ServeOptions {
  std::string listen = "127.0.0.1:8080";
  std::string data_dir = "data";
  std::vector<std::string> house_files;
  bool demo = false;
  double demo_slot_s = 0.5;
  bool replay = false;
  bool replace_stored_houses = false;
  long long max_future_s = 600;
  int retention_days = 30;
  long long retention_interval_s = 3600;
  long long max_db_pages = 0;  // testing: a small page limit acts as a full disk
  bool allow_remote = false;
  std::string read_token_file;
  long long max_body_bytes = 1 << 20;
  long long max_samples = 1000;
  int http_threads = 32;
  int step_workers = 2;
  int max_queued_steps = 16;
  int overload_retry_after_s = 5;
  int timeout_s = 5;
  std::string log_format = "human";
  std::string log_level = "info";
  std::string web_static;
  std::string share_dir;
  AutomationCliOptions automation;  // --mqtt-*, fetchers (server/automation_adapters.h)
  // Model versions and fits (docs/identification.md).
  std::string new_house_mode = "shadow";
  bool adopt_accepted_fits = false;
  std::string identify_at;  // HH:MM UTC; empty: no nightly fit
  int identify_days = 14;
  int identify_max_iterations = 40;
  double identify_time_budget_s = 900.0;
};

bool json_logs = false;

// The text as a JSON string's contents (without the quotes), for the JSON-lines log pattern.
std::string JsonEscape(const std::string& text) {
  const std::string quoted =
      nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return quoted.substr(1, quoted.size() - 2);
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

int RunServe(const ServeOptions& o) {
  if (!o.share_dir.empty()) SetShareDir(o.share_dir);
  const std::string& listen = o.listen;
  const std::string& data_dir = o.data_dir;
  std::vector<std::string> house_files = o.house_files;
  const bool demo = o.demo;
  const double demo_slot_s = o.demo_slot_s;
  const std::string web_static = o.web_static.empty() ? WebStaticDir() : o.web_static;
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos) return UsageError(kCommand, "--listen needs HOST:PORT");
  std::string host = listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  const std::string port_text = listen.substr(colon + 1);
  char* end = nullptr;
  const long port_long = std::strtol(port_text.c_str(), &end, 10);
  if (port_text.empty() || *end != '\0' || port_long < 0 || port_long > 65535) {
    return UsageError(kCommand, "--listen: '" + port_text + "' is not a port (0-65535)");
  }
  const int port = static_cast<int>(port_long);
  if (!IsLoopback(host) && !o.allow_remote) {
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

  json_logs = o.log_format == "json";
  if (json_logs) {
    spdlog::set_pattern(R"({"time":"%Y-%m-%dT%H:%M:%S.%eZ","level":"%l","message":"%v"})",
                        spdlog::pattern_time_type::utc);
  } else {
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %^%l%$ %v", spdlog::pattern_time_type::utc);
  }
  spdlog::set_level(spdlog::level::from_str(o.log_level));

  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) {
    spdlog::error(Msg("cannot create data folder " + data_dir + ": " + ec.message()));
    return 1;
  }
  // One server per data folder, before anything in it is touched.
  StatusOr<DataDirLock> lock = DataDirLock::Acquire(data_dir);
  if (!lock.ok()) {
    spdlog::error(Msg(lock.status().message()));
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
  api_options.max_body_bytes = static_cast<size_t>(o.max_body_bytes);
  options.max_samples_per_request = static_cast<size_t>(o.max_samples);
  options.step_workers = o.step_workers;
  options.max_queued_steps = o.max_queued_steps;
  options.overload_retry_after_s = o.overload_retry_after_s;
  if (o.max_queued_steps + o.step_workers >= o.http_threads) {
    spdlog::warn(Msg("--max-queued-steps " + std::to_string(o.max_queued_steps) +
                     " plus --step-workers " + std::to_string(o.step_workers) +
                     " leaves no --http-threads (" + std::to_string(o.http_threads) +
                     ") free for reads while steps wait"));
  }
  options.max_future_s = o.max_future_s;
  options.retention_s = static_cast<int64_t>(o.retention_days) * 86400;
  options.retention_interval_s = o.retention_interval_s;
  // The demo drives its house through a winter of 2021.
  options.accept_past_data = o.replay || o.demo;
  api_options.write_token = token->token;
  // A sketched new house (POST /api/v1/houses with "sketch") scales the default house.
  if (HouseFileResult reference = LoadHouseFile(DefaultHouseFile()); reference.ok()) {
    api_options.sketch_reference = std::make_shared<const HouseConfig>(reference.house);
  }
  api_options.web_static_dir = web_static;
  api_options.vendor_uplot_dir = VendorUplotDir();
  options.version = HEATMPC_VERSION;
  options.now_s = [] { return static_cast<int64_t>(std::time(nullptr)); };
  options.log_error = [](const std::string& message) { spdlog::error(Msg(message)); };
  options.log_info = [](const std::string& message) { spdlog::info(Msg(message)); };
  options.new_house_mode = o.new_house_mode;
  options.adopt_accepted_fits = o.adopt_accepted_fits;
  options.identify_days = o.identify_days;
  options.identify_max_iterations = o.identify_max_iterations;
  options.identify_time_budget_s = o.identify_time_budget_s;
  if (!o.identify_at.empty()) {
    int hours = -1, minutes = -1;
    char tail = 0;
    if (std::sscanf(o.identify_at.c_str(), "%2d:%2d%c", &hours, &minutes, &tail) != 2 ||
        hours < 0 || hours > 23 || minutes < 0 || minutes > 59) {
      return UsageError(kCommand, "--identify-at needs HH:MM (UTC), got '" + o.identify_at + "'");
    }
    options.identify_at_minute = hours * 60 + minutes;
  }
  if (!o.read_token_file.empty()) {
    auto read_token = ReadTokenFile(o.read_token_file);
    if (!read_token.ok()) {
      spdlog::error(Msg(read_token.status().message()));
      return 1;
    }
    api_options.read_token = *read_token;
  }
  for (const FieldProblems& invalid : {options.Validate(), api_options.Validate()}) {
    if (!invalid.empty()) return UsageError(kCommand, JoinProblems(invalid));
  }
  const std::string db_path = data_dir + "/heatmpc.sqlite";
  db::StoreOptions store_options;
  store_options.max_page_count = o.max_db_pages;
  auto store = db::Store::Open(db_path, store_options);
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
    const std::string json = HouseToJson(house);
    if (auto stored = service.Find(house.id); stored != nullptr) {
      // The rule for a house already stored: the stored file is served unless the given one
      // says the same, or the operator asked to replace it. Never silently the other one.
      // A file that is one of the house's model versions (the file it was created with, say,
      // with a fit adopted since) is not an edit: the active version is served.
      int file_version = 0;
      if (auto versions = service.ModelVersions(house.id); versions.ok()) {
        for (const db::ModelVersionRecord& v : *versions) {
          if (v.house_json == json) file_version = v.version;
        }
      }
      if (HouseToJson(stored->house()) != json && file_version > 0 && !o.replace_stored_houses) {
        spdlog::info(Msg("house '" + house.id + "': " + file + " is its model version " +
                         std::to_string(file_version) + "; serving the active version " +
                         std::to_string(stored->model_version()) +
                         " (choose versions with PUT /api/v1/houses/" + house.id +
                         "/model/active)"));
      } else if (HouseToJson(stored->house()) != json) {
        if (!o.replace_stored_houses) {
          spdlog::error(
              Msg("house '" + house.id + "' is stored with a different house file than " + file +
                  ": start with --replace-stored-houses to replace the stored one (its history "
                  "stays), or without --house to serve the stored one, or change it with PUT "
                  "/api/v1/houses/" +
                  house.id));
          return 1;
        }
        std::vector<std::string> notes;
        if (Status s = service.ReplaceHouse(house, json, &notes); !s.ok()) {
          spdlog::error(Msg("house " + file + ": " + s.message()));
          return 1;
        }
        std::string joined;
        for (const std::string& n : notes) joined += "; " + n;
        spdlog::info(Msg("house '" + house.id + "': stored file replaced by " + file + joined));
      }
    } else if (Status s = service.AddHouse(house, json); !s.ok()) {
      spdlog::error(Msg("house " + file + ": " + s.message()));
      return 1;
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

  // Home automation: MQTT bridge and forecast fetchers share settings and reports with the API.
  auto automation = std::make_shared<service::Automation>(service.store());
  api_options.automation = automation;
  // Tariffs set with PUT .../forecast-sources before a restart stay in force.
  for (const auto& h : service.Houses()) {
    if (automation->Origin(h->house().id) == "api") {
      h->SetTariffs(automation->Effective(h->house()).tariffs);
    }
  }
  auto router = api::BuildRouter(&service, api_options);
  httplib::Server server;
  HttpOptions http;
  http.threads = o.http_threads;
  http.read_timeout_s = o.timeout_s;
  http.write_timeout_s = o.timeout_s;
  http.max_body_bytes = api_options.max_body_bytes;
  BindRouter(&server, router.get(), http,
             [](const std::string& method, const std::string& path, int status, double ms) {
               spdlog::debug(Msg(method + " " + path + " " + std::to_string(status) + " " +
                                 std::to_string(ms) + " ms"));
             });

  // SO_REUSEADDR only: a restart may bind while old connections linger in TIME_WAIT, but
  // httplib's default SO_REUSEPORT would let a second server share the port and split the
  // requests between them.
  server.set_socket_options([](int sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  const int bound_port =
      port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, port) ? port : -1);
  if (bound_port < 0) {
    spdlog::error(Msg("cannot listen on " + listen + ": " + std::strerror(errno) +
                      (errno == EADDRINUSE ? " (another program, perhaps another heatmpc serve, "
                                             "listens there; choose another --listen port)"
                                           : "")));
    return 1;
  }
  if (WidenListenBacklog(bound_port, SOMAXCONN) == 0) {
    spdlog::warn(Msg("could not widen the listen backlog; bursts of new connections may wait"));
  }
  spdlog::info(Msg("listening on http://" + host + ":" + std::to_string(bound_port) + " (data " +
                   db_path + ")"));
  // After "listening": thinning a long backlog must not delay the first request.
  service.StartRetention();
  AutomationAdapters adapters;
  const std::string adapters_error =
      adapters.Start(&service, automation.get(), o.automation, api_options.max_body_bytes,
                     HEATMPC_VERSION, [](int level, const std::string& m) {
                       if (level == 0) spdlog::info(Msg(m));
                       if (level == 1) spdlog::warn(Msg(m));
                       if (level >= 2) spdlog::error(Msg(m));
                     });
  if (!adapters_error.empty()) return UsageError(kCommand, adapters_error);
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
  adapters.Stop();  // MQTT: "offline", then the commands already received run
  if (demo_thread.joinable()) demo_thread.join();
  pthread_kill(signal_thread.native_handle(), SIGTERM);
  signal_thread.join();
  spdlog::info(Msg("stopped; every acknowledged write is committed"));
  return listened ? 0 : 1;
}

}  // namespace

void AddServeCommand(CLI::App* parent, CommandRun* run) {
  auto o = std::make_shared<ServeOptions>();
  CLI::App* c = parent->add_subcommand(
      kCommand,
      "run the REST server (docs/api.md; OpenAPI at /openapi.json, dashboard at /) for one or more "
      "houses");
  c->footer(
      "Writes need 'Authorization: Bearer <token>': HEATMPC_TOKEN, or DIR/token (created on "
      "first start, mode 0600). SIGTERM or SIGINT stops gracefully. One server per data folder "
      "(DIR/heatmpc.lock).");
  c->add_option("--listen", o->listen,
                "HOST:PORT; a non-loopback host needs --allow-remote; port 0 picks a free one")
      ->capture_default_str();
  c->add_option("--data-dir", o->data_dir, "database (DIR/heatmpc.sqlite), token and lock")
      ->capture_default_str();
  c->add_option("--house", o->house_files,
                "serve this house file (repeatable; default <share>/houses/bk2020.json)")
      ->check(ReadableFile("house file"));
  c->add_flag("--replace-stored-houses", o->replace_stored_houses,
              "a --house whose id is stored with a different file replaces the stored file "
              "(history kept); without it such a start is refused");
  c->add_flag("--demo", o->demo,
              "also drive the first house from the plant simulator in accelerated time");
  c->add_option("--demo-slot-s", o->demo_slot_s, "wall seconds per simulated 15 minutes")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  c->add_flag("--allow-remote", o->allow_remote, "allow a non-loopback --listen address");
  c->add_flag("--replay", o->replay,
              "accept data far in the past on houses without history (replays and simulations "
              "such as simulate --via-http; implied by --demo)");
  c->add_option("--max-future-s", o->max_future_s,
                "samples and steps may be this far ahead of the server's clock, s")
      ->check(CLI::Range(0LL, 86400LL))
      ->capture_default_str();
  c->add_option("--retention-days", o->retention_days,
                "raw samples, loop snapshots and full-resolution history kept, days; older "
                "history is thinned to quarter-hour means (kept for years), and older data is "
                "refused on a house without history")
      ->check(CLI::Range(1, 36500))
      ->capture_default_str();
  c->add_option("--retention-interval-s", o->retention_interval_s,
                "how often the background thinning runs, s")
      ->check(CLI::Range(1LL, 86400LL))
      ->capture_default_str();
  // Testing only (hidden): SQLite's page limit, so a test can fill the database.
  c->add_option("--max-db-pages", o->max_db_pages, "")
      ->check(CLI::Range(0LL, 4294967294LL))
      ->group("");
  c->add_option("--read-token-file", o->read_token_file,
                "require this token (or the write token) for API reads too")
      ->check(ReadableFile("token file"));
  c->add_option("--max-body-bytes", o->max_body_bytes, "request body limit (larger is 413)")
      ->check(CLI::Range(1024LL, 1LL << 30))
      ->capture_default_str();
  c->add_option("--max-samples", o->max_samples, "samples per measurements request (more is 413)")
      ->check(CLI::Range(1LL, 1000000LL))
      ->capture_default_str();
  c->add_option("--http-threads", o->http_threads, "HTTP worker threads, one per open connection")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  c->add_option("--step-workers", o->step_workers, "control-step threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  c->add_option("--max-queued-steps", o->max_queued_steps,
                "control steps that may wait for a step worker; a write that would step beyond "
                "is refused with 503 overloaded and Retry-After (docs/service.md)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  c->add_option("--overload-retry-after-s", o->overload_retry_after_s,
                "Retry-After of a 503 answer, s")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  c->add_option("--timeout-s", o->timeout_s, "read/write timeout per connection, s")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  c->add_option("--log-format", o->log_format, "human or json (JSON lines)")
      ->check(CLI::IsMember({"human", "json"}))
      ->capture_default_str();
  c->add_option("--log-level", o->log_level, "debug, info, warn or error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}))
      ->capture_default_str();
  c->add_option("--web-static", o->web_static, "dashboard folder (default <share>/web-static)")
      ->check(CLI::ExistingDirectory);
  c->add_option("--share-dir", o->share_dir,
                "what the program ships with (default <bin>/../share/heatmpc or "
                "$HEATMPC_SHARE_DIR)")
      ->check(CLI::ExistingDirectory);
  c->add_option("--new-house-mode", o->new_house_mode,
                "mode of a house created on this server: shadow (setpoints advisory until a fit "
                "passes validation and the house is switched to active) or active")
      ->check(CLI::IsMember({"shadow", "active"}))
      ->capture_default_str();
  c->add_flag("--adopt-accepted-fits", o->adopt_accepted_fits,
              "an accepted fit becomes the active model version at once, and a house in shadow "
              "mode switches to active (default: the user chooses, PUT .../model/active)");
  c->add_option("--identify-at", o->identify_at,
                "HH:MM UTC (wall clock): fit every house nightly from its last --identify-days "
                "when its data are rich enough (default: no nightly fit)");
  c->add_option("--identify-days", o->identify_days,
                "window of the nightly fit and the default of POST .../model/fits, days")
      ->check(CLI::Range(6, 365))
      ->capture_default_str();
  c->add_option("--identify-max-iterations", o->identify_max_iterations,
                "a fit's budget: Levenberg-Marquardt iterations per stage")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  c->add_option("--identify-time-budget-s", o->identify_time_budget_s,
                "a fit's wall-clock budget, s (0: none); a fit that reaches it stops, is "
                "validated and stored as rejected with the reason (nightly and POST "
                ".../model/fits, whose time_budget_s may ask for less)")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  AddAutomationOptions(c, &o->automation);
  c->callback([o, run] { *run = [o] { return RunServe(*o); }; });
}

}  // namespace heatmpc::cli
