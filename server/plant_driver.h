#pragma once
// Drives one house through the REST API from the plant simulator (core/sim/plant.h):
// every 15 minutes it posts the plant's noisy measurement (which runs the control step),
// reads the setpoints back, and integrates the plant under them; every hour it puts the
// weather and price forecasts the Forecaster would give (core/sim/forecaster.h).
// Used by `heatmpc serve --demo` and `heatmpc bench server`.
//
// Thread-safety: one call per thread; calls for different houses may run in parallel.

#include <atomic>
#include <cstdint>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc::cli {

struct DriveOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string token;
  std::string house_id;
  int64_t start_time_s = 1609459200;  // 2021-01-01T00:00:00Z (the synthetic winter)
  int days = 1;
  uint64_t seed = 1;
  double wall_s_per_slot = 0.0;  // pace: at least this much wall time per slot; 0 = flat out
  const std::atomic<bool>* stop = nullptr;
  bool verbose = false;  // one line per simulated hour on stderr
  // A reference storm, as an automation nudging rooms does: after each slot's step, with
  // this probability, 1-3 random rooms get a new reference in [19, 23] C (PUT
  // .../references), so the next sample replans inside the hour. 0 = never.
  double reference_change_probability = 0.0;
};

struct DriveResult {
  int slots = 0;
  int control_steps = 0;
  double wall_s = 0.0;
  std::string error;  // empty on success
  int reference_changes = 0;
  // The heat pump's on/off command as served: switches, of which at a quarter-hour that is
  // not a full hour, and the shortest completed on and off runs (s; -1 when none).
  int heat_pump_switches = 0;
  int mid_hour_switches = 0;
  // Reference changes after a mid-hour switch in the same hour (the replans that once
  // aborted the server).
  int changes_after_mid_hour_switch = 0;
  int64_t shortest_on_run_s = -1;
  int64_t shortest_off_run_s = -1;
  int plant_restart_refusals = 0;      // the plant refused a restart inside its minimum off-time
  std::map<std::string, int> sources;  // setpoint source -> slots
};

DriveResult DriveHouseOverHttp(const HouseConfig& house, const DriveOptions& options);

// The newest time the server holds for the house (its last control step or newest sample,
// house clock; 0 when it has neither), so a drive can resume after it; an error message
// when the house cannot be read.
struct StoredTimeResult {
  int64_t newest_s = 0;
  std::string error;
};
StoredTimeResult NewestStoredTime(const DriveOptions& options);

// The setpoints of a GET .../setpoints body (docs/api.md) for the slot starting at time_s, as the
// plant applies them: a missing field is the safe value (heat pump off, valves shut).
Setpoints PlantSetpointsFromServed(const nlohmann::json& body, const HouseConfig& house,
                                   int64_t time_s);

}  // namespace heatmpc::cli
