#pragma once
// The service: the houses this server hosts, their storage, the worker pool and metrics.
// No global mutable state: everything hangs off one Service object.
//
// Thread-safety: all methods may be called from any thread. The house registry is guarded
// by a shared mutex (lookups share it; adding a house takes it briefly); each house guards
// itself (see HouseRuntime).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "db/store.h"
#include "service/control_engine.h"
#include "service/fit_jobs.h"
#include "service/house_runtime.h"
#include "service/metrics.h"
#include "service/service_options.h"
#include "service/thread_annotations.h"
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

  // Model versions, fits and mode (docs/identification.md). Every call names the house;
  // NotFound for an unknown house (field empty) or version/job.
  StatusOr<std::vector<db::ModelVersionRecord>> ModelVersions(const std::string& id) const;
  StatusOr<db::ModelVersionRecord> ModelVersion(const std::string& id, int version) const;
  StatusOr<db::HouseModelRecord> HouseModel(const std::string& id) const;
  // Makes a stored version the house's model: the running house is retired and reopened
  // with the version's house file, the estimators carrying on from their state (same
  // rooms), so the setpoints do not jump. *notes says what to know.
  Status ActivateModelVersion(const std::string& id, int version, std::vector<std::string>* notes);
  // "shadow" or "active" (InvalidArgument, field /mode, otherwise).
  Status SetMode(const std::string& id, const std::string& mode);
  // Queues a fit of the stored samples in [from_s, to_s) after checking the window and its
  // data (InvalidArgument naming /from or /to and why; FailedPrecondition with reason
  // "fit_in_progress" when the house has a fit queued or running). Stores the job.
  // time_budget_s: this fit's wall-clock budget, in (0, identify_time_budget_s] (0: the
  // server's; InvalidArgument naming /time_budget_s otherwise).
  StatusOr<db::FitJobRecord> StartFit(const std::string& id, int64_t from_s, int64_t to_s,
                                      const std::string& requested_by, double time_budget_s = 0.0);
  StatusOr<db::FitJobRecord> FitJob(const std::string& id, int64_t job) const;
  StatusOr<std::vector<db::FitJobRecord>> FitJobs(const std::string& id) const;
  // A queued job is cancelled at once; a running one is stopped (Identify's should_stop)
  // and waited for (a few milliseconds; at most 5 s), so the answer says cancelled and
  // nothing was stored. FailedPrecondition "job_finished" for a job that already ended.
  StatusOr<db::FitJobRecord> CancelFit(const std::string& id, int64_t job);
  // The nightly run: for every house, a fit of its last identify_days when its data are
  // rich enough (the same checks as StartFit); one line per house says what happened.
  std::vector<std::string> RunNightlyFits();
  // The excitation day (thesis Table 2.1, docs/identification.md): HouseRuntime's
  // RequestExcitation / CancelExcitation for the house (NotFound for an unknown one).
  Status RequestExcitationDay(const std::string& id, int64_t start_s);
  Status CancelExcitationDay(const std::string& id);
  // The request and how far the house has got with it.
  struct ExcitationDayStatus {
    std::optional<int64_t> requested_start_s;  // none: no request
    int64_t start_s = 0, end_s = 0;            // the day, from the slot of the request
    // "none", "scheduled" (not begun), "acting" (the last slot stepped lies inside the day)
    // or "finished".
    std::string state = "none";
    int slots = 0;                            // of the day
    int slots_done = 0;                       // stepped inside it (counting the one in force)
    int slot_s = 0;                           // length of one
    std::vector<std::string> opening_order;   // room ids, in the order they open
    std::vector<std::string> scheduled_open;  // the schedule's open valves now (acting only)
  };
  StatusOr<ExcitationDayStatus> ExcitationDay(const std::string& id) const;
  // Blocks until no fit is queued or running (tests).
  void WaitForFits();

  std::shared_ptr<HouseRuntime> Find(const std::string& id) const;
  std::vector<std::shared_ptr<HouseRuntime>> Houses() const;
  std::string StoredHouseJson(const std::string& id) const;

  // Retention (docs/service.md): thins, for every house, the days older than its newest
  // time minus options().retention_s, one day per transaction, at most max_days days in
  // all (0 = until none is left). *days_thinned counts them. Safe to run beside requests:
  // each day's transaction holds the database's writer for a few milliseconds.
  Status ThinOnce(int64_t max_days, int64_t* days_thinned);
  // Runs ThinOnce in a background thread now and every options().retention_interval_s
  // until the Service is destroyed.
  void StartRetention();

  const ServiceOptions& options() const { return options_; }
  db::Store* store() const { return store_.get(); }
  Metrics& metrics() { return metrics_; }
  double uptime_s() const;
  // Control steps waiting for a worker now (the overload bound is options().max_queued_steps).
  int queued_steps() const { return pool_.queued(); }

 private:
  // One line for the operator's log (ServiceOptions::log_info; the server logs it): houses
  // created and deleted, fits queued, started and ended, versions switched, mode changes.
  void LogInfo(const std::string& message) const {
    if (options_.log_info) options_.log_info(message);
  }
  StatusOr<std::shared_ptr<HouseRuntime>> OpenRuntime(const HouseConfig& house);
  // Records version 1 (the house file) and the mode for a house that has none yet.
  Status EnsureModelRecord(const std::string& id, const std::string& house_json,
                           const std::string& mode);
  // Sets the runtime's advisory flag and model version from the store.
  Status ApplyModel(HouseRuntime* runtime);
  // Retires the running house, commits the switch (commit), reopens it with house and
  // publishes it.
  Status SwitchLocked(const HouseConfig& house, const std::string& house_json,
                      const std::function<Status(int64_t house_time_s, bool same_rooms)>& commit,
                      std::vector<std::string>* notes) REQUIRES(create_mutex_);
  // The fit window's data, checked (StartFit and the job).
  StatusOr<IdentificationData> FitData(const HouseRuntime& house, int64_t from_s, int64_t to_s,
                                       IdentificationOptions* options) const;
  void RunFitJob(db::FitJobRecord job, const std::atomic<bool>& cancelled);
  void NightlyLoop();

  const ServiceOptions options_;
  const std::unique_ptr<db::Store> store_;
  const ControlEngineFactory factory_;
  Metrics metrics_;
  WorkerPool pool_;
  const std::chrono::steady_clock::time_point started_;
  mutable SharedMutex houses_mutex_;
  std::map<std::string, std::shared_ptr<HouseRuntime>> houses_ GUARDED_BY(houses_mutex_);
  std::map<std::string, std::string> house_json_ GUARDED_BY(houses_mutex_);
  Mutex create_mutex_;  // serialises house creation (not lookups)
  // The nightly scheduler (only with identify_at_minute >= 0).
  Mutex nightly_mutex_;
  std::condition_variable nightly_wake_;
  bool stopping_ GUARDED_BY(nightly_mutex_) = false;
  std::thread nightly_;
  // Last: destroyed first, so a running fit finishes while everything it uses exists.
  std::unique_ptr<service::FitJobs> fit_jobs_;
  Mutex retention_mutex_;
  std::condition_variable retention_wake_;
  bool retention_stopping_ GUARDED_BY(retention_mutex_) = false;
  std::thread retention_thread_;
};

}  // namespace heatmpc::service
