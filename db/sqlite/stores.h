#pragma once
// The SQLite backend of the per-aggregate store interfaces, over shared Connections.

#include <memory>

#include "db/forecast_store.h"
#include "db/house_store.h"
#include "db/sample_store.h"
#include "db/sqlite/connections.h"
#include "db/step_store.h"

namespace heatmpc::db::sqlite {

class SqliteHouseStore final : public HouseStore {
 public:
  explicit SqliteHouseStore(Connections* connections) : connections_(connections) {}

  Status CreateHouse(const StoredHouse& house) override;
  StatusOr<std::vector<StoredHouse>> Houses() override;
  Status ReplaceHouse(const std::string& house_id, const std::string& house_json,
                      const EventRecord& event) override;
  Status DeleteHouse(const std::string& house_id) override;
  Status Rewind(const std::string& house_id, int64_t from_s, const EventRecord& event) override;
  Status SaveForecastSourceSettings(const std::string& house_id, const std::string& settings_json,
                                    int64_t updated_at_s) override;
  StatusOr<std::optional<std::string>> ForecastSourceSettings(const std::string& house_id) override;
  Status AddModelVersion(const std::string& house_id, ModelVersionRecord* version, bool activate,
                         const EventRecord& event) override;
  Status ActivateModelVersion(const std::string& house_id, int version,
                              const EventRecord& event) override;
  StatusOr<std::vector<ModelVersionRecord>> ModelVersions(const std::string& house_id,
                                                          bool with_reports) override;
  StatusOr<std::optional<ModelVersionRecord>> ModelVersion(const std::string& house_id,
                                                           int version) override;
  StatusOr<HouseModelRecord> HouseModel(const std::string& house_id) override;
  Status SetHouseMode(const std::string& house_id, const std::string& mode, int64_t updated_at_s,
                      const EventRecord& event) override;
  Status AddFitJob(FitJobRecord* job) override;
  Status UpdateFitJob(const FitJobRecord& job) override;
  StatusOr<std::optional<FitJobRecord>> FitJob(const std::string& house_id, int64_t id) override;
  StatusOr<std::vector<FitJobRecord>> FitJobs(const std::string& house_id, int limit) override;
  Status FailUnfinishedFitJobs(int64_t now_s, const std::string& reason, int* marked) override;

 private:
  Connections* const connections_;
};

class SqliteSampleStore final : public SampleStore {
 public:
  explicit SqliteSampleStore(Connections* connections) : connections_(connections) {}

  Status AddMeasurements(const std::string& house_id, const std::vector<MeasurementRecord>& samples,
                         const std::vector<std::string>& replaced_series,
                         int64_t received_at_s) override;
  StatusOr<std::optional<MeasurementRecord>> LatestMeasurement(
      const std::string& house_id) override;
  StatusOr<std::vector<MeasurementRecord>> Measurements(const std::string& house_id, int64_t from_s,
                                                        int64_t to_s) override;
  Status DeleteMeasurements(const std::string& house_id, int64_t from_s, int64_t to_s,
                            const std::vector<std::string>& replaced_series,
                            const EventRecord& event, int64_t* deleted) override;
  StatusOr<std::vector<SeriesPoint>> Series(const std::string& house_id, const std::string& series,
                                            int64_t from_s, int64_t to_s) override;
  StatusOr<std::optional<std::pair<int64_t, int64_t>>> SeriesTimeSpan(
      const std::string& house_id) override;
  Status ThinDay(const std::string& house_id, const std::vector<std::string>& series,
                 const ThinLimits& limits, ThinReport* report) override;

 private:
  Connections* const connections_;
};

class SqliteStepStore final : public StepStore {
 public:
  explicit SqliteStepStore(Connections* connections) : connections_(connections) {}

  Status SaveStep(const std::string& house_id, const StepRecord& step,
                  const SampleBatch* samples) override;
  StatusOr<std::optional<LoopStateRecord>> LatestLoopState(const std::string& house_id) override;
  StatusOr<std::optional<int64_t>> StepComputedAt(const std::string& house_id,
                                                  int64_t time_s) override;
  StatusOr<std::vector<EventRecord>> Events(const std::string& house_id, const std::string& kind,
                                            int64_t from_s, int64_t to_s) override;
  StatusOr<int64_t> CountEvents(const std::string& house_id, const std::string& kind,
                                int64_t from_s, int64_t to_s) override;

 private:
  Connections* const connections_;
};

class SqliteForecastStore final : public ForecastStore {
 public:
  explicit SqliteForecastStore(Connections* connections) : connections_(connections) {}

  Status ReplaceForecast(const std::string& house_id, const std::string& kind, int64_t issued_at_s,
                         int64_t received_at_s,
                         const std::vector<ForecastPointRecord>& points) override;
  StatusOr<std::vector<ForecastPointRecord>> Forecast(const std::string& house_id,
                                                      const std::string& kind, int64_t from_s,
                                                      int64_t to_s) override;
  StatusOr<int64_t> ForecastIssuedAt(const std::string& house_id, const std::string& kind) override;
  Status SaveReferences(const std::string& house_id, const std::vector<ReferenceRecord>& changes,
                        int64_t house_time_s, int64_t changed_at_s) override;
  StatusOr<std::map<std::string, double>> References(const std::string& house_id) override;
  StatusOr<std::map<std::string, StoredReference>> ReferencesWithTimes(
      const std::string& house_id) override;
  Status SaveReferenceSetting(const std::string& house_id, const std::string& kind,
                              const std::optional<std::string>& body, int64_t house_time_s,
                              int64_t updated_at_s, const EventRecord& event) override;
  StatusOr<std::optional<std::string>> ReferenceSetting(const std::string& house_id,
                                                        const std::string& kind) override;

 private:
  Connections* const connections_;
};

}  // namespace heatmpc::db::sqlite
