#pragma once
// Control steps (setpoints, plans, loop snapshots and the step's history values) and
// events. SaveStep may carry the samples that opened the slot: one transaction with them.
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

class StepStore {
 public:
  virtual ~StepStore() = default;

  // Stores a step; with samples, also stores them as AddMeasurements would, in the same
  // transaction (the samples that opened the slot and its step: one commit, one fsync).
  virtual Status SaveStep(const std::string& house_id, const StepRecord& step,
                          const SampleBatch* samples = nullptr) = 0;
  virtual StatusOr<std::optional<LoopStateRecord>> LatestLoopState(const std::string& house_id) = 0;
  // Wall clock at which the step of slot time_s ran, if it is stored.
  virtual StatusOr<std::optional<int64_t>> StepComputedAt(const std::string& house_id,
                                                          int64_t time_s) = 0;
  // Events of one kind in [from_s, to_s), oldest first.
  virtual StatusOr<std::vector<EventRecord>> Events(const std::string& house_id,
                                                    const std::string& kind, int64_t from_s,
                                                    int64_t to_s) = 0;
  virtual StatusOr<int64_t> CountEvents(const std::string& house_id, const std::string& kind,
                                        int64_t from_s, int64_t to_s) = 0;
};

}  // namespace heatmpc::db
