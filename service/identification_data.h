#pragma once
// The identification data set (core/identification) of a window of a house's stored
// samples (docs/identification.md, "From stored samples"): one 15-minute sample per slot,
// each field the newest value at most max_age_s old (home automation posts per sensor).
// A sample at time t takes its room temperatures at t and its inputs (outdoor temperature,
// irradiance, supply temperature, valves, heat pump power) from what was reported at
// t + 900 s: the plant and home automation report the valves, supply temperature and mean
// power of the period that just ended, which is the zero-order hold of IdentificationSample.
// The heat pump heated in a period when its electric power was above the house's
// operation.heat_pump_on_threshold_w (standby draws some).
//
// Thread-safety: a free function on plain values.

#include <cstdint>
#include <vector>

#include "core/common/status.h"
#include "core/house/house.h"
#include "core/identification/identification.h"
#include "core/signals/signals.h"

namespace heatmpc::service {

// samples: stored samples in time order, from at least max_age_s before from_s to to_s.
// The data set covers the slots [from_s, to_s) (from_s rounded up to a slot). Errors
// (kInvalidArgument, field "/from" or "/to"): an empty or reversed window, and an input
// missing for longer than max_age_s (a gap: its time and field named). Room temperatures
// may be missing (they add no residual); what the fit needs beyond that
// (CheckIdentificationData) is checked by Identify.
StatusOr<IdentificationData> BuildIdentificationData(const HouseConfig& house,
                                                     const std::vector<Measurement>& samples,
                                                     int64_t from_s, int64_t to_s,
                                                     double max_age_s);

}  // namespace heatmpc::service
