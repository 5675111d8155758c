#pragma once
// Reading a house's history: one series (GET .../history), and the KPIs over a window
// (GET .../kpis) from the stored samples, references and prices through the one KPI
// implementation (core/kpis). Series named "forecast.*" come from the stored forecasts,
// the rest from the series table; names are those of the series catalogue.
//
// Thread-safety: free functions; the store is thread-safe.

#include <cstdint>
#include <string>
#include <vector>

#include "core/kpis/kpis.h"
#include "db/store.h"
#include "service/series_catalogue.h"

namespace heatmpc::service {

// kNotFound (reason "unknown_series") for a name the catalogue does not have.
StatusOr<std::vector<db::SeriesPoint>> ReadSeries(db::Store* store, const HouseConfig& house,
                                                  const std::string& series, int64_t from_s,
                                                  int64_t to_s);

// Each sample holds until the next one, at most hold_max_s (longer gaps count as unknown).
StatusOr<Kpis> ComputeKpis(db::Store* store, const HouseConfig& house, int64_t from_s, int64_t to_s,
                           double comfort_band_k, double hold_max_s);

}  // namespace heatmpc::service
