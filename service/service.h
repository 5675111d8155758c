#pragma once
// The service: the houses this server hosts, their storage, the worker pool and metrics.
// No global mutable state: everything hangs off one Service object.
//
// Thread-safety: all methods may be called from any thread. The house registry is guarded
// by a shared mutex (lookups share it; adding a house takes it briefly); each house guards
// itself (see HouseRuntime).

#include <chrono>
#include <map>
#include <memory>
#include <shared_mutex>
#include <string>
#include <vector>

#include "db/store.h"
#include "service/control_engine.h"
#include "service/house_runtime.h"
#include "service/metrics.h"
#include "service/service_options.h"
#include "service/worker_pool.h"

namespace heatmpc::service {

class Service {
 public:
  Service(ServiceOptions options, std::unique_ptr<db::Store> store, ControlEngineFactory factory);
  ~Service();

  // Opens every house stored in the database (restoring its state).
  Status LoadStoredHouses();
  // Adds a house; stores it first when not stored yet. A house already stored keeps its
  // stored file (FailedPrecondition only when persist_new is false and the id exists).
  Status AddHouse(const HouseConfig& house, const std::string& house_json);
  // POST /api/v1/houses: FailedPrecondition when the id exists.
  Status CreateHouse(const HouseConfig& house, const std::string& house_json);
  // Replaces a stored house's file; its history stays. The running house is retired (its
  // in-flight write finishes first; later writes to it are refused) and reopened from the
  // store with the new file: the estimators carry on when the rooms are the same, else they
  // restart. *notes says which, and what to check. NotFound for an unknown id.
  Status ReplaceHouse(const HouseConfig& house, const std::string& house_json,
                      std::vector<std::string>* notes);
  // Deletes the house and everything stored for it. NotFound for an unknown id.
  Status DeleteHouse(const std::string& id);

  std::shared_ptr<HouseRuntime> Find(const std::string& id) const;
  std::vector<std::shared_ptr<HouseRuntime>> Houses() const;
  std::string StoredHouseJson(const std::string& id) const;

  const ServiceOptions& options() const { return options_; }
  db::Store* store() const { return store_.get(); }
  Metrics& metrics() { return metrics_; }
  double uptime_s() const;
  // Control steps waiting for a worker now (the overload bound is options().max_queued_steps).
  int queued_steps() const { return pool_.queued(); }

 private:
  StatusOr<std::shared_ptr<HouseRuntime>> OpenRuntime(const HouseConfig& house);

  const ServiceOptions options_;
  const std::unique_ptr<db::Store> store_;
  const ControlEngineFactory factory_;
  Metrics metrics_;
  WorkerPool pool_;
  const std::chrono::steady_clock::time_point started_;
  mutable std::shared_mutex houses_mutex_;
  std::map<std::string, std::shared_ptr<HouseRuntime>> houses_;  // GUARDED_BY(houses_mutex_)
  std::map<std::string, std::string> house_json_;                // GUARDED_BY(houses_mutex_)
  std::mutex create_mutex_;  // serialises house creation (not lookups)
};

}  // namespace heatmpc::service
