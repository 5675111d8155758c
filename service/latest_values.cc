#include "service/latest_values.h"

#include <algorithm>

#include "core/common/time.h"

namespace heatmpc::service {
namespace {

template <typename F, typename T>
void Take(F* field, const std::optional<T>& value, int64_t time_s) {
  if (value && time_s >= field->time_s) {
    field->value = value;
    field->time_s = time_s;
  }
}

}  // namespace

LatestValues::LatestValues(const HouseConfig& house)
    : house_(&house), rooms_(house.rooms.size()), valves_(house.rooms.size()) {}

void LatestValues::Add(const Measurement& m) {
  for (size_t i = 0; i < rooms_.size(); ++i) {
    if (i < m.room_temperature_k.size()) Take(&rooms_[i], m.room_temperature_k[i], m.time_s);
    if (i < m.valves_open.size()) Take(&valves_[i], m.valves_open[i], m.time_s);
  }
  Take(&outdoor_, m.outdoor_temperature_k, m.time_s);
  Take(&irradiance_, m.solar_irradiance_w_m2, m.time_s);
  Take(&supply_, m.supply_temperature_k, m.time_s);
  Take(&return_, m.return_temperature_k, m.time_s);
  Take(&electric_, m.heat_pump_electric_power_w, m.time_s);
  Take(&pv_, m.pv_power_w, m.time_s);
  newest_s_ = std::max(newest_s_, m.time_s);
}

void LatestValues::Clear() {
  rooms_.assign(house_->rooms.size(), {});
  valves_.assign(house_->rooms.size(), {});
  outdoor_ = irradiance_ = supply_ = return_ = electric_ = pv_ = {};
  newest_s_ = 0;
}

int64_t LatestValues::newest_room_s() const {
  int64_t newest = 0;
  for (const auto& r : rooms_) {
    if (r.value) newest = std::max(newest, r.time_s);
  }
  return newest;
}

Measurement LatestValues::At(int64_t time_s, double max_age_s,
                             std::vector<std::string>* left_out) const {
  Measurement m;
  m.time_s = time_s;
  m.room_temperature_k.assign(rooms_.size(), std::nullopt);
  m.valves_open.assign(rooms_.size(), std::nullopt);
  auto usable = [&](const auto& field) {
    return field.value && field.time_s <= time_s &&
           static_cast<double>(time_s - field.time_s) <= max_age_s;
  };
  auto old = [&](const std::string& name, const auto& field) {
    if (left_out == nullptr || !field.value || usable(field)) return;
    left_out->push_back(name + " (last " + FormatTime(field.time_s) + ")");
  };
  for (size_t i = 0; i < rooms_.size(); ++i) {
    const std::string room = "room " + house_->rooms[i].id;
    if (usable(rooms_[i])) {
      m.room_temperature_k[i] = rooms_[i].value;
    } else if (left_out != nullptr) {
      left_out->push_back(rooms_[i].value ? room + " (last " + FormatTime(rooms_[i].time_s) + ")"
                                          : room + " (no value yet)");
    }
    if (usable(valves_[i])) m.valves_open[i] = valves_[i].value;
  }
  struct Scalar {
    const char* name;
    const Field<double>& field;
    std::optional<double>* out;
  };
  for (const Scalar& s :
       {Scalar{"outdoor temperature", outdoor_, &m.outdoor_temperature_k},
        Scalar{"solar irradiance", irradiance_, &m.solar_irradiance_w_m2},
        Scalar{"supply temperature", supply_, &m.supply_temperature_k},
        Scalar{"return temperature", return_, &m.return_temperature_k},
        Scalar{"heat pump electric power", electric_, &m.heat_pump_electric_power_w},
        Scalar{"PV power", pv_, &m.pv_power_w}}) {
    if (usable(s.field)) {
      *s.out = s.field.value;
    } else {
      old(s.name, s.field);
    }
  }
  return m;
}

}  // namespace heatmpc::service
