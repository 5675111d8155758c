#pragma once
// The forecasts a house's next control steps use, kept in memory beside the store: each
// PUT replaces its kind from its first point onwards (docs/api.md, "Forecasts"), a step sees the
// window around its slot, and points too old to matter are dropped after each step.
//
// Thread-safety: none; the owning HouseRuntime guards it with its write mutex.

#include <cstdint>

#include "core/signals/signals.h"
#include "service/wire_input.h"

namespace heatmpc::service {

class ForecastBuffer {
 public:
  // Prices are kept this far behind a slot: past the last price point the loop falls back
  // on the same hour a day earlier, s.
  static constexpr int64_t kKeepBehindS = 2 * 86400;
  // A step sees this far ahead (the flex horizon is at most 96 h), s.
  static constexpr int64_t kWindowAheadS = 3 * 86400;

  void Replace(const ParsedForecast& forecast);
  // Adds one stored point (at start-up, in time order).
  void Restore(ForecastKind kind, int64_t time_s, double value_a, double value_b);
  void NoteIssued(int64_t issued_at_s);
  // What a step in the slot starting at slot_s sees.
  Forecasts WindowFor(int64_t slot_s) const;
  void DropBefore(int64_t before_s);

 private:
  Forecasts all_;
};

}  // namespace heatmpc::service
