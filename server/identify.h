#pragma once
// The history a `heatmpc simulate` run records, as identification data (server/identify.cc),
// for `heatmpc identify` and the campaign's shadow-then-fit mode.

#include <string>
#include <vector>

#include "core/house/house.h"
#include "core/identification/identification.h"
#include "core/sim/closed_loop.h"

namespace heatmpc::cli {

// Rows are means over [t, t + 900 s) with the room temperatures at the period's end, so
// sample k takes its inputs from row k and its room temperatures from row k - 1 (the value
// at the start of its period): the zero-order-hold convention of IdentificationSample.
IdentificationData IdentificationDataFromRows(const HouseConfig& house,
                                              const std::vector<TimeSeriesRow>& rows,
                                              const std::string& source);

}  // namespace heatmpc::cli
