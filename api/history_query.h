#pragma once
// Reading history series (GET .../history) and the KPIs over a window (GET .../kpis).
// Series named "forecast.*" come from the stored forecasts; the rest from series_points.

#include <cstdint>
#include <string>
#include <vector>

#include "api/house_runtime.h"
#include "db/store.h"

namespace heatmpc::api {

StatusOr<std::vector<db::SeriesPoint>> ReadSeries(db::Store* store, const HouseConfig& house,
                                                  const std::string& series, int64_t from_s,
                                                  int64_t to_s);

struct Kpis {
  double comfort_rms_k = 0.0;    // RMS of measured room temperature - reference, all rooms
  double discomfort_kh = 0.0;    // integral of |T - ref| beyond the band, summed over rooms
  double energy_kwh = 0.0;       // heat-pump electric energy
  double grid_energy_kwh = 0.0;  // max(0, electric - PV) integrated
  double cost_dkk = 0.0;         // grid energy times the hour's price
  int64_t fallback_steps = 0;
  int64_t room_samples = 0;
};

// Each sample holds until the next one, at most hold_max_s (gaps count as nothing).
StatusOr<Kpis> ComputeKpis(db::Store* store, const HouseConfig& house, int64_t from_s, int64_t to_s,
                           double comfort_band_k, double hold_max_s);

}  // namespace heatmpc::api
