#pragma once
// What the house is told about its future: forecasts (weather, prices, PV), reference
// changes and the reference settings (weekly schedule, away).
//
// Every write method is one transaction: it commits fully (durable on return) or changes
// nothing. Thread-safety: an implementation is safe to call from any thread.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "db/records.h"

namespace heatmpc::db {

class ForecastStore {
 public:
  virtual ~ForecastStore() = default;

  // Deletes the kind's points from points.front().time_s on and inserts points.
  virtual Status ReplaceForecast(const std::string& house_id, const std::string& kind,
                                 int64_t issued_at_s, int64_t received_at_s,
                                 const std::vector<ForecastPointRecord>& points) = 0;
  virtual StatusOr<std::vector<ForecastPointRecord>> Forecast(const std::string& house_id,
                                                              const std::string& kind,
                                                              int64_t from_s, int64_t to_s) = 0;
  // Time of the newest forecast issue of a kind (0 = none).
  virtual StatusOr<int64_t> ForecastIssuedAt(const std::string& house_id,
                                             const std::string& kind) = 0;
  // Appends reference changes. (The history series reference_c.<room> holds the reference
  // each control step used, written by SaveStep.)
  virtual Status SaveReferences(const std::string& house_id,
                                const std::vector<ReferenceRecord>& changes, int64_t house_time_s,
                                int64_t changed_at_s) = 0;
  // The newest reference per room that has one.
  virtual StatusOr<std::map<std::string, double>> References(const std::string& house_id) = 0;
  // The same with the house time of each (a manual reference holds until the room's next
  // scheduled switch point after it).
  virtual StatusOr<std::map<std::string, StoredReference>> ReferencesWithTimes(
      const std::string& house_id) = 0;
  // Replaces (body) or deletes (nullopt) the house's reference setting of kind "schedule"
  // or "away" and records event, in one transaction.
  virtual Status SaveReferenceSetting(const std::string& house_id, const std::string& kind,
                                      const std::optional<std::string>& body, int64_t house_time_s,
                                      int64_t updated_at_s, const EventRecord& event) = 0;
  // The body the last SaveReferenceSetting stored; nullopt when none (or deleted).
  virtual StatusOr<std::optional<std::string>> ReferenceSetting(const std::string& house_id,
                                                                const std::string& kind) = 0;
};

}  // namespace heatmpc::db
