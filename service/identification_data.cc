#include "service/identification_data.h"

#include <cmath>

#include "core/common/time.h"
#include "service/latest_values.h"

namespace heatmpc::service {

StatusOr<IdentificationData> BuildIdentificationData(const HouseConfig& house,
                                                     const std::vector<Measurement>& samples,
                                                     int64_t from_s, int64_t to_s,
                                                     double max_age_s) {
  constexpr int64_t kSlotS = 900;
  if (to_s <= from_s) {
    return InvalidArgument("the window ends (" + FormatTime(to_s) + ") at or before it starts (" +
                           FormatTime(from_s) + ")")
        .WithField("/to");
  }
  IdentificationData data;
  for (const RoomConfig& r : house.rooms) data.room_ids.push_back(r.id);
  data.sample_time_s = static_cast<double>(kSlotS);
  data.source = "stored samples of house '" + house.id + "', " + FormatTime(from_s) + " .. " +
                FormatTime(to_s);
  const size_t n = house.rooms.size();
  LatestValues latest(house);
  size_t next = 0;
  auto take_until = [&](int64_t t) {
    while (next < samples.size() && samples[next].time_s <= t) latest.Add(samples[next++]);
  };
  const int64_t first_s = (from_s + kSlotS - 1) / kSlotS * kSlotS;
  for (int64_t t = first_s; t + kSlotS <= to_s; t += kSlotS) {
    take_until(t);
    const Measurement at = latest.At(t, max_age_s, nullptr);
    take_until(t + kSlotS);
    const Measurement period = latest.At(t + kSlotS, max_age_s, nullptr);
    auto gap = [&](const std::string& what) {
      return InvalidArgument("no " + what + " within " +
                             std::to_string(static_cast<int>(max_age_s / 60)) + " min of " +
                             FormatTime(t + kSlotS) +
                             " (a gap in the data): choose a window without gaps")
          .WithField("/from");
    };
    IdentificationSample s;
    s.time_s = t;
    s.room_temperature_k = at.room_temperature_k;
    if (!period.outdoor_temperature_k) return gap("outdoor temperature");
    if (!period.supply_temperature_k) return gap("supply temperature");
    if (!period.heat_pump_electric_power_w) return gap("heat pump electric power");
    s.outdoor_temperature_k = *period.outdoor_temperature_k;
    // No irradiance sensor: no sun (the fit then leaves the solar gains at the prior).
    s.solar_irradiance_w_m2 = period.solar_irradiance_w_m2.value_or(0.0);
    s.supply_temperature_k = *period.supply_temperature_k;
    s.heat_pump_on = *period.heat_pump_electric_power_w > house.operation.heat_pump_on_threshold_w;
    s.valves_open.resize(n);
    for (size_t i = 0; i < n; ++i) {
      if (!period.valves_open[i]) return gap("valve position of room " + house.rooms[i].id);
      s.valves_open[i] = *period.valves_open[i];
    }
    data.samples.push_back(std::move(s));
  }
  if (data.samples.empty()) {
    return InvalidArgument("the window " + FormatTime(from_s) + " .. " + FormatTime(to_s) +
                           " holds no whole 15-minute slot")
        .WithField("/to");
  }
  return data;
}

}  // namespace heatmpc::service
