#pragma once
// Everything the service stores about its houses (docs/service.md, "Storage schema";
// docs/scaling.md, "What a backend must give"), by aggregate:
//   houses()     houses, model versions, mode, fit jobs, forecast-source settings
//   samples()    measurement samples, the history series, retention
//   steps()      control steps (setpoints, plans, loop snapshots) and events
//   forecasts()  forecasts, reference changes, reference settings
// Each is an interface (db/*_store.h) a backend implements; Store::Open gives the SQLite
// backend (db/sqlite/), every aggregate over the same connections and file, so a
// transaction of one aggregate may write rows of another (SaveStep with its samples,
// DeleteHouse, Rewind).
//
// Thread-safety: safe to call from any thread (see db/sqlite/connections.h).

#include <cstdint>
#include <memory>
#include <string>

#include "core/common/status.h"
#include "db/forecast_store.h"
#include "db/house_store.h"
#include "db/records.h"
#include "db/sample_store.h"
#include "db/step_store.h"

namespace heatmpc::db {

namespace sqlite {
class Connections;
}

class Store {
 public:
  // Opens (creating if needed) the SQLite database at path.
  static StatusOr<std::unique_ptr<Store>> Open(const std::string& path,
                                               const StoreOptions& options = {});
  ~Store();

  HouseStore& houses() { return *houses_; }
  SampleStore& samples() { return *samples_; }
  StepStore& steps() { return *steps_; }
  ForecastStore& forecasts() { return *forecasts_; }

  // Sets the page limit (StoreOptions); 0 restores SQLite's default maximum.
  Status SetMaxPageCount(int64_t pages);

 private:
  Store() = default;

  std::unique_ptr<sqlite::Connections> connections_;
  std::unique_ptr<HouseStore> houses_;
  std::unique_ptr<SampleStore> samples_;
  std::unique_ptr<StepStore> steps_;
  std::unique_ptr<ForecastStore> forecasts_;
};

}  // namespace heatmpc::db
