#pragma once
// Houses and what belongs to the house as a whole: its file, its model versions, its mode
// and its fit jobs, and the forecast-source settings the API set (docs/scaling.md, "What a
// backend must give"). DeleteHouse and Rewind reach every aggregate's rows of the house:
// they are the house's lifecycle, one transaction each.
//
// Every write method is one transaction: it commits fully (durable on return) or changes
// nothing. Thread-safety: an implementation is safe to call from any thread.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "db/records.h"

namespace heatmpc::db {

class HouseStore {
 public:
  virtual ~HouseStore() = default;

  // FailedPrecondition when the id exists.
  virtual Status CreateHouse(const StoredHouse& house) = 0;
  virtual StatusOr<std::vector<StoredHouse>> Houses() = 0;
  // Replaces the stored house file (the history stays) and records the event.
  virtual Status ReplaceHouse(const std::string& house_id, const std::string& house_json,
                              const EventRecord& event) = 0;
  // Deletes the house and everything stored for it. NotFound when it does not exist.
  virtual Status DeleteHouse(const std::string& house_id) = 0;
  // Rewinds the house's clock: deletes everything it received or decided at or after
  // from_s (samples, history points, setpoints, plans, loop states, events), keeps its
  // references and forecasts, and records the event. One transaction.
  virtual Status Rewind(const std::string& house_id, int64_t from_s, const EventRecord& event) = 0;
  // A house's forecast-source settings (JSON of the house file's "forecast_sources"
  // section) as the API set them, replacing earlier ones; nullopt when never set.
  virtual Status SaveForecastSourceSettings(const std::string& house_id,
                                            const std::string& settings_json,
                                            int64_t updated_at_s) = 0;
  virtual StatusOr<std::optional<std::string>> ForecastSourceSettings(
      const std::string& house_id) = 0;
  // Model versions (docs/identification.md). Appends a version (numbered after the newest)
  // and records the event; with activate, the version also becomes the house's file and its
  // active version. One transaction. *version gets the number.
  virtual Status AddModelVersion(const std::string& house_id, ModelVersionRecord* version,
                                 bool activate, const EventRecord& event) = 0;
  // Makes a stored version the house's file and active version, records the event.
  // NotFound for an unknown version.
  virtual Status ActivateModelVersion(const std::string& house_id, int version,
                                      const EventRecord& event) = 0;
  // All versions, oldest first; report_json left empty unless with_reports.
  virtual StatusOr<std::vector<ModelVersionRecord>> ModelVersions(const std::string& house_id,
                                                                  bool with_reports) = 0;
  virtual StatusOr<std::optional<ModelVersionRecord>> ModelVersion(const std::string& house_id,
                                                                   int version) = 0;
  // The house's active version and mode ({0, "active"} when never recorded).
  virtual StatusOr<HouseModelRecord> HouseModel(const std::string& house_id) = 0;
  // Sets the mode ("shadow" or "active") and records the event.
  virtual Status SetHouseMode(const std::string& house_id, const std::string& mode,
                              int64_t updated_at_s, const EventRecord& event) = 0;
  // Fit jobs. AddFitJob assigns job->id.
  virtual Status AddFitJob(FitJobRecord* job) = 0;
  virtual Status UpdateFitJob(const FitJobRecord& job) = 0;
  virtual StatusOr<std::optional<FitJobRecord>> FitJob(const std::string& house_id, int64_t id) = 0;
  // Newest first, at most limit.
  virtual StatusOr<std::vector<FitJobRecord>> FitJobs(const std::string& house_id, int limit) = 0;
  // At start: every job left queued or running by a stop or crash is marked failed with
  // the reason (nothing it would have changed was changed). *marked counts them.
  virtual Status FailUnfinishedFitJobs(int64_t now_s, const std::string& reason, int* marked) = 0;
};

}  // namespace heatmpc::db
