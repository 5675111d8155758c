#include "core/io/house_file.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/io/actuation_section.h"
#include "core/signals/reference_schedule.h"

namespace heatmpc {
namespace {

using nlohmann::json;

// One description of the file layout serves both reading and writing: each Visit*
// function names every field once, and a Reader or a Writer walks it.
enum class Need { kRequired, kOptional };

// The house file's names of each enum-valued setting, read and written from one table.
template <typename E>
struct EnumName {
  const char* name;
  E value;
};
constexpr EnumName<HeatTracking> kHeatTrackingNames[] = {
    {"delivered", HeatTracking::kDeliveredToFloors}, {"eq_3_34", HeatTracking::kConsumptionEq334}};
constexpr EnumName<UpperLayer> kUpperLayerNames[] = {{"auto", UpperLayer::kAuto},
                                                     {"single_zone", UpperLayer::kSingleZone},
                                                     {"per_room", UpperLayer::kPerRoom}};
constexpr EnumName<ExportRule> kExportRuleNames[] = {{"none", ExportRule::kNone},
                                                     {"spot_minus_fee", ExportRule::kSpotMinusFee},
                                                     {"fixed", ExportRule::kFixed}};
constexpr EnumName<PriceBeyondPublished> kPriceBeyondPublishedNames[] = {
    {"same_hour_yesterday", PriceBeyondPublished::kSameHourYesterday},
    {"forecast", PriceBeyondPublished::kForecast}};

// "must be \"a\", \"b\" or \"c\"".
template <typename E, size_t N>
std::string MustBeOneOf(const EnumName<E> (&names)[N]) {
  std::string text = "must be ";
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) text += i + 1 == N ? " or " : ", ";
    text += std::string("\"") + names[i].name + "\"";
  }
  return text;
}

class Reader {
 public:
  Reader(const json& object, std::string path, FieldProblems* problems)
      : object_(object), path_(std::move(path)), problems_(problems) {}

  bool ok_object() const { return object_.is_object(); }
  const std::string& path() const { return path_; }

  void Field(const char* key, double& value, Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    if (!item->is_number()) return Fail(key, "must be a number");
    value = item->get<double>();
    if (!std::isfinite(value)) Fail(key, "must be finite");
  }
  void Field(const char* key, int& value, Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    if (!item->is_number_integer()) return Fail(key, "must be an integer");
    const auto v = item->get<long long>();
    if (v < -1000000000LL || v > 1000000000LL) return Fail(key, "integer out of range");
    value = static_cast<int>(v);
  }
  void Field(const char* key, bool& value, Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    if (!item->is_boolean()) return Fail(key, "must be true or false");
    value = item->get<bool>();
  }
  void Field(const char* key, std::vector<double>& values, Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    if (!item->is_array()) return Fail(key, "must be an array of numbers");
    values.clear();
    for (size_t i = 0; i < item->size(); ++i) {
      if (!(*item)[i].is_number()) {
        problems_->push_back(
            {path_ + "/" + Escape(key) + "/" + std::to_string(i), "must be a number"});
        continue;
      }
      values.push_back((*item)[i].get<double>());
    }
  }
  // An optional array written only when not empty (an absent field keeps old files as
  // they were).
  void OptionalList(const char* key, std::vector<double>& values) { Field(key, values); }
  void Field(const char* key, std::string& value, Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    if (!item->is_string()) return Fail(key, "must be a string");
    value = item->get<std::string>();
  }
  void Field(const char* key, HeatTracking& value, Need need = Need::kOptional) {
    EnumField(key, value, kHeatTrackingNames, need);
  }
  void Field(const char* key, ExportRule& value, Need need = Need::kOptional) {
    EnumField(key, value, kExportRuleNames, need);
  }
  void Field(const char* key, UpperLayer& value, Need need = Need::kOptional) {
    EnumField(key, value, kUpperLayerNames, need);
  }
  void Field(const char* key, PriceBeyondPublished& value, Need need = Need::kOptional) {
    EnumField(key, value, kPriceBeyondPublishedNames, need);
  }
  template <typename E, size_t N>
  void EnumField(const char* key, E& value, const EnumName<E> (&names)[N], Need need) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    const std::string text = item->is_string() ? item->get<std::string>() : std::string();
    for (const EnumName<E>& n : names) {
      if (text == n.name) {
        value = n.value;
        return;
      }
    }
    Fail(key, MustBeOneOf(names));
  }
  // The comfort band: band_k is shorthand for a symmetric band, and band_cold_k /
  // band_warm_k, when given, override their side (docs/house-file.md).
  void ComfortBand(ComfortConfig& c) {
    if (object_.contains("band_k")) {
      double symmetric_k = c.band_cold_k;
      Field("band_k", symmetric_k);
      if (!(symmetric_k >= 0.0 && symmetric_k <= 10.0)) Fail("band_k", "must be between 0 and 10");
      c.band_cold_k = symmetric_k;
      c.band_warm_k = symmetric_k;
    }
    Field("band_cold_k", c.band_cold_k);
    Field("band_warm_k", c.band_warm_k);
  }
  // A two-element array of strings, e.g. the rooms an inner wall joins.
  void Pair(const char* key, std::string& first, std::string& second) {
    const json* item = Find(key, Need::kRequired);
    if (item == nullptr) return;
    if (!item->is_array() || item->size() != 2 || !(*item)[0].is_string() ||
        !(*item)[1].is_string()) {
      return Fail(key, "must be an array of two room ids");
    }
    first = (*item)[0].get<std::string>();
    second = (*item)[1].get<std::string>();
  }
  // A time of day "HH:MM" (00:00-23:59), as minutes after midnight.
  void ClockTime(const char* key, int& minute, Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    const std::string text = item->is_string() ? item->get<std::string>() : std::string();
    int hours = -1, minutes = -1;
    char tail = 0;
    if (text.size() != 5 || text[2] != ':' ||
        std::sscanf(text.c_str(), "%2d:%2d%c", &hours, &minutes, &tail) != 2 || hours < 0 ||
        hours > 23 || minutes < 0 || minutes > 59) {
      return Fail(key, "must be a time of day \"HH:MM\" (00:00-23:59)");
    }
    minute = hours * 60 + minutes;
  }
  // Weekday names ["mon", ..., "sun"] as 0 (Monday) .. 6.
  void Weekdays(const char* key, std::vector<int>& days) {
    const json* item = Find(key, Need::kOptional);
    if (item == nullptr) return;
    if (!item->is_array()) return Fail(key, "must be an array of weekdays (\"mon\" .. \"sun\")");
    days.clear();
    for (size_t i = 0; i < item->size(); ++i) {
      const int day = (*item)[i].is_string() ? WeekdayFromName((*item)[i].get<std::string>()) : -1;
      if (day < 0) {
        problems_->push_back({path_ + "/" + Escape(key) + "/" + std::to_string(i),
                              "must be one of \"mon\", \"tue\", \"wed\", \"thu\", \"fri\", "
                              "\"sat\", \"sun\""});
        continue;
      }
      days.push_back(day);
    }
  }
  // One of two words, e.g. "lock" (true) or "cap" (false).
  void Choice(const char* key, bool& value, const char* if_true, const char* if_false,
              Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    const std::string text = item->is_string() ? item->get<std::string>() : std::string();
    if (text == if_true) {
      value = true;
    } else if (text == if_false) {
      value = false;
    } else {
      Fail(key, std::string("must be \"") + if_true + "\" or \"" + if_false + "\"");
    }
  }
  // A field that must not be there (it belongs to another kind of object).
  void Absent(const char* key, const char* why) {
    if (Find(key, Need::kOptional) != nullptr) Fail(key, why);
  }
  // A section written only when it differs from its default (written_when is for the
  // Writer; reading it is an ordinary optional section).
  template <typename T, typename Visit>
  void SectionUnlessDefault(const char* key, T& value, Visit visit, bool /*written_when*/) {
    Section(key, value, visit);
  }
  template <typename T, typename Visit>
  void Section(const char* key, T& value, Visit visit, Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    if (!item->is_object()) return Fail(key, "must be an object");
    Reader inner(*item, path_ + "/" + key, problems_);
    visit(inner, value);
    inner.RejectUnknownKeys();
  }
  template <typename T, typename Visit>
  void List(const char* key, std::vector<T>& values, Visit visit, Need need = Need::kOptional) {
    const json* item = Find(key, need);
    if (item == nullptr) return;
    if (!item->is_array()) return Fail(key, "must be an array");
    values.clear();
    for (size_t i = 0; i < item->size(); ++i) {
      const std::string element_path = path_ + "/" + key + "/" + std::to_string(i);
      if (!(*item)[i].is_object()) {
        problems_->push_back({element_path, "must be an object"});
        continue;
      }
      T value{};
      Reader inner((*item)[i], element_path, problems_);
      visit(inner, value);
      inner.RejectUnknownKeys();
      values.push_back(std::move(value));
    }
  }
  void RejectUnknownKeys() {
    for (auto it = object_.begin(); it != object_.end(); ++it) {
      if (!it.key().empty() && it.key()[0] == '_') continue;  // comments
      if (!seen_.count(it.key())) {
        problems_->push_back({path_ + "/" + Escape(it.key()), "unknown field"});
      }
    }
  }

 private:
  // JSON pointer escaping (RFC 6901).
  static std::string Escape(const std::string& key) {
    std::string out;
    for (char c : key) {
      if (c == '~')
        out += "~0";
      else if (c == '/')
        out += "~1";
      else
        out += c;
    }
    return out;
  }
  const json* Find(const char* key, Need need) {
    seen_.insert(key);
    auto it = object_.find(key);
    if (it == object_.end()) {
      if (need == Need::kRequired) Fail(key, "is required");
      return nullptr;
    }
    return &*it;
  }
  void Fail(const char* key, const std::string& message) {
    problems_->push_back({path_ + "/" + Escape(key), message});
  }

  const json& object_;
  std::string path_;
  FieldProblems* problems_;
  std::set<std::string> seen_;
};

class Writer {
 public:
  explicit Writer(json* object) : object_(object) {}
  template <typename T>
  void Field(const char* key, T& value, Need = Need::kOptional) {
    (*object_)[key] = value;
  }
  void Field(const char* key, HeatTracking& value, Need = Need::kOptional) {
    EnumField(key, value, kHeatTrackingNames);
  }
  void Field(const char* key, ExportRule& value, Need = Need::kOptional) {
    EnumField(key, value, kExportRuleNames);
  }
  void Field(const char* key, UpperLayer& value, Need = Need::kOptional) {
    EnumField(key, value, kUpperLayerNames);
  }
  void Field(const char* key, PriceBeyondPublished& value, Need = Need::kOptional) {
    EnumField(key, value, kPriceBeyondPublishedNames);
  }
  template <typename E, size_t N>
  void EnumField(const char* key, E value, const EnumName<E> (&names)[N]) {
    for (const EnumName<E>& n : names) {
      if (value == n.value) (*object_)[key] = n.name;
    }
  }
  void OptionalList(const char* key, std::vector<double>& values) {
    if (!values.empty()) (*object_)[key] = values;
  }
  void Pair(const char* key, std::string& first, std::string& second) {
    (*object_)[key] = json::array({first, second});
  }
  void ClockTime(const char* key, int& minute, Need = Need::kOptional) {
    char text[8];
    std::snprintf(text, sizeof text, "%02d:%02d", (minute / 60) % 100, minute % 60);
    (*object_)[key] = text;
  }
  // Written only when some days are given (none: every day).
  void Weekdays(const char* key, std::vector<int>& days) {
    if (days.empty()) return;
    json array = json::array();
    for (int d : days) array.push_back(WeekdayName(d));
    (*object_)[key] = std::move(array);
  }
  void Choice(const char* key, bool& value, const char* if_true, const char* if_false,
              Need = Need::kOptional) {
    (*object_)[key] = value ? if_true : if_false;
  }
  void Absent(const char*, const char*) {}
  template <typename T, typename Visit>
  void SectionUnlessDefault(const char* key, T& value, Visit visit, bool written) {
    if (written) Section(key, value, visit);
  }
  void ComfortBand(ComfortConfig& c) {
    (*object_)["band_cold_k"] = c.band_cold_k;
    (*object_)["band_warm_k"] = c.band_warm_k;
  }
  template <typename T, typename Visit>
  void Section(const char* key, T& value, Visit visit, Need = Need::kOptional) {
    json inner = json::object();
    Writer writer(&inner);
    visit(writer, value);
    (*object_)[key] = std::move(inner);
  }
  template <typename T, typename Visit>
  void List(const char* key, std::vector<T>& values, Visit visit, Need = Need::kOptional) {
    json array = json::array();
    for (T& value : values) {
      json inner = json::object();
      Writer writer(&inner);
      visit(writer, value);
      array.push_back(std::move(inner));
    }
    (*object_)[key] = std::move(array);
  }

 private:
  json* object_;
};

constexpr Need kRequired = Need::kRequired;

template <typename V>
void VisitRoom(V& v, RoomConfig& r) {
  v.Field("id", r.id, kRequired);
  v.Field("name", r.name);
  v.Field("floor", r.floor, kRequired);
  v.Field("floor_area_m2", r.floor_area_m2, kRequired);
  v.Field("circuits", r.circuits);
  v.Field("nominal_flow_kg_per_s", r.nominal_flow_kg_per_s, kRequired);
  v.Field("floor_capacity_j_per_k", r.floor_capacity_j_per_k, kRequired);
  v.Field("air_capacity_j_per_k", r.air_capacity_j_per_k, kRequired);
  v.Field("solar_gain_w", r.solar_gain_w, kRequired);
  v.Field("floor_conductance_w_per_k", r.floor_conductance_w_per_k, kRequired);
  v.Field("ambient_conductance_w_per_k", r.ambient_conductance_w_per_k, kRequired);
  v.Field("floor_bias", r.floor_bias, kRequired);
  v.Field("return_factor", r.return_factor, kRequired);
  v.OptionalList("daily_gains_w", r.daily_gains_w);
}

template <typename V>
void VisitWall(V& v, InnerWallConfig& w) {
  v.Field("id", w.id, kRequired);
  v.Pair("rooms", w.room_a, w.room_b);
  v.Field("conductance_w_per_k", w.conductance_w_per_k, kRequired);
}

template <typename V>
void VisitSingleZone(V& v, SingleZoneConfig& s) {
  v.Field("floor_capacity_j_per_k", s.floor_capacity_j_per_k, kRequired);
  v.Field("air_capacity_j_per_k", s.air_capacity_j_per_k, kRequired);
  v.Field("solar_gain_w", s.solar_gain_w, kRequired);
  v.Field("floor_conductance_w_per_k", s.floor_conductance_w_per_k, kRequired);
  v.Field("ambient_conductance_w_per_k", s.ambient_conductance_w_per_k, kRequired);
}

template <typename V>
void VisitHeatPump(V& v, HeatPumpConfig& h) {
  v.Field("k0_w", h.k0_w);
  v.Field("c0_w", h.c0_w);
  v.Field("c1", h.c1);
  v.Field("c2_per_w", h.c2_per_w);
  v.Field("electric_power_min_w", h.electric_power_min_w);
  v.Field("electric_power_max_w", h.electric_power_max_w);
  v.Field("min_on_time_s", h.min_on_time_s);
  v.Field("min_off_time_s", h.min_off_time_s);
  v.Field("supply_temperature_min_c", h.supply_temperature_min_c);
  v.Field("supply_temperature_max_c", h.supply_temperature_max_c);
}

template <typename V>
void VisitComfort(V& v, ComfortConfig& c) {
  v.Field("reference_min_c", c.reference_min_c);
  v.Field("reference_max_c", c.reference_max_c);
  v.Field("default_reference_c", c.default_reference_c);
  v.Field("floor_temperature_min_c", c.floor_temperature_min_c);
  v.Field("floor_temperature_max_c", c.floor_temperature_max_c);
  v.ComfortBand(c);
}

template <typename V>
void VisitOperation(V& v, OperationConfig& o) {
  v.Field("stale_after_s", o.stale_after_s);
  v.Field("frost_reference_c", o.frost_reference_c);
  v.Field("measurement_max_age_s", o.measurement_max_age_s);
  v.Field("heat_pump_on_threshold_w", o.heat_pump_on_threshold_w);
}

template <typename V>
void VisitSolar(V& v, SolarConfig& s) {
  v.Field("irradiance_full_scale_w_m2", s.irradiance_full_scale_w_m2);
  v.Field("pv_area_m2", s.pv_area_m2);
  v.Field("pv_efficiency", s.pv_efficiency);
}

template <typename V>
void VisitEstimator(V& v, EstimatorConfig& e) {
  v.Field("sample_time_s", e.sample_time_s);
  v.Field("initial_temperature_c", e.initial_temperature_c);
  v.Field("initial_variance_k2", e.initial_variance_k2);
  v.Field("floor_process_variance_k2", e.floor_process_variance_k2);
  v.Field("room_process_variance_k2", e.room_process_variance_k2);
  v.Field("measurement_variance_k2", e.measurement_variance_k2);
  v.Field("heat_disturbance_variance_w2", e.heat_disturbance_variance_w2);
  v.Field("initial_heat_disturbance_variance_w2", e.initial_heat_disturbance_variance_w2);
}

template <typename V>
void VisitComfortMpc(V& v, ComfortMpcConfig& c) {
  v.Field("sample_time_s", c.sample_time_s);
  v.Field("horizon_steps", c.horizon_steps);
  v.Field("big_m_epsilon_k", c.big_m_epsilon_k);
  v.Field("room_error_scale_k", c.room_error_scale_k);
  v.Field("heat_error_scale_w", c.heat_error_scale_w);
  v.Field("heat_weight_factor", c.heat_weight_factor);
  v.Field("supply_temperature_scale_k", c.supply_temperature_scale_k);
  v.Field("slack_weight", c.slack_weight);
  v.Field("floor_violation_weight_per_k", c.floor_violation_weight_per_k);
  v.Field("floor_violation_weight_per_k2", c.floor_violation_weight_per_k2);
  v.Field("heat_tracking", c.heat_tracking);
  v.Field("min_heat_while_running", c.min_heat_while_running);
  v.Field("max_supply_drop_k", c.max_supply_drop_k);
  v.Field("time_budget_ms", c.time_budget_ms);
}

template <typename V>
void VisitFlexMpc(V& v, FlexMpcConfig& f) {
  v.Field("sample_time_s", f.sample_time_s);
  v.Field("horizon_steps", f.horizon_steps);
  v.Field("tracking_weight_dkk_per_k2", f.tracking_weight_dkk_per_k2);
  v.Field("terminal_slack_weight_dkk_per_k2", f.terminal_slack_weight_dkk_per_k2);
  v.Field("start_cost_dkk", f.start_cost_dkk);
  v.Field("room_check", f.room_check);
  v.Field("room_check_margin_k", f.room_check_margin_k);
  v.Field("upper_layer", f.upper_layer);
  v.Field("prices_beyond_published", f.prices_beyond_published);
  v.Field("room_below_reference_dkk_per_k_h", f.room_below_reference_dkk_per_k_h);
  v.Field("room_cold_dkk_per_k_h", f.room_cold_dkk_per_k_h);
  v.Field("room_warm_dkk_per_k_h", f.room_warm_dkk_per_k_h);
  v.Field("time_budget_ms", f.time_budget_ms);
  v.Field("optimality_gap_dkk", f.optimality_gap_dkk);
}

template <typename V>
void VisitForecastSources(V& v, ForecastSourcesConfig& f) {
  v.Section("prices", f.prices, [](auto& w, PriceSourceConfig& p) {
    w.Field("enabled", p.enabled);
    w.Field("provider", p.provider);
    w.Field("area", p.area);
    w.Field("refresh_interval_s", p.refresh_interval_s);
  });
  v.Section("weather", f.weather, [](auto& w, WeatherSourceConfig& x) {
    w.Field("enabled", x.enabled);
    w.Field("provider", x.provider);
    w.Field("latitude_deg", x.latitude_deg);
    w.Field("longitude_deg", x.longitude_deg);
    w.Field("refresh_interval_s", x.refresh_interval_s);
  });
  v.Section("tariffs", f.tariffs, [](auto& w, TariffConfig& t) {
    w.Field("network_tariff_dkk_per_kwh", t.network_tariff_dkk_per_kwh);
    w.Field("network_tariff_summer_dkk_per_kwh", t.network_tariff_summer_dkk_per_kwh);
    w.Field("other_dkk_per_kwh", t.other_dkk_per_kwh);
    w.Field("vat_factor", t.vat_factor);
    w.Field("uploaded_prices_are_spot", t.uploaded_prices_are_spot);
    w.Field("export_rule", t.export_rule);
    w.Field("export_fee_dkk_per_kwh", t.export_fee_dkk_per_kwh);
    w.Field("export_price_dkk_per_kwh", t.export_price_dkk_per_kwh);
  });
}

template <typename V>
void VisitGridLimitWindow(V& v, GridLimitWindowConfig& w) {
  v.Weekdays("weekdays", w.weekdays);
  v.ClockTime("start", w.start_minute, kRequired);
  v.ClockTime("end", w.end_minute, kRequired);
  v.Choice("kind", w.lock, "lock", "cap", kRequired);
  if (w.lock) {
    v.Absent("electric_power_max_w", "only a window of kind \"cap\" has a power limit");
  } else {
    v.Field("electric_power_max_w", w.electric_power_max_w, kRequired);
  }
}

template <typename V>
void VisitGridLimits(V& v, GridLimitsConfig& g) {
  v.Field("max_locks_per_day", g.max_locks_per_day);
  v.List("windows", g.windows,
         [](auto& w, GridLimitWindowConfig& x) { VisitGridLimitWindow(w, x); });
}

template <typename V>
void VisitHouse(V& v, HouseConfig& h) {
  v.Field("id", h.id, kRequired);
  v.Field("name", h.name);
  v.Field("water_specific_heat_j_per_kg_k", h.water_specific_heat_j_per_kg_k);
  v.List(
      "rooms", h.rooms, [](auto& w, RoomConfig& r) { VisitRoom(w, r); }, kRequired);
  v.List("inner_walls", h.inner_walls, [](auto& w, InnerWallConfig& x) { VisitWall(w, x); });
  v.Section(
      "single_zone", h.single_zone, [](auto& w, SingleZoneConfig& x) { VisitSingleZone(w, x); },
      kRequired);
  v.Section("heat_pump", h.heat_pump, [](auto& w, HeatPumpConfig& x) { VisitHeatPump(w, x); });
  v.Section("comfort", h.comfort, [](auto& w, ComfortConfig& x) { VisitComfort(w, x); });
  v.Section("operation", h.operation, [](auto& w, OperationConfig& x) { VisitOperation(w, x); });
  v.Section("solar", h.solar, [](auto& w, SolarConfig& x) { VisitSolar(w, x); });
  v.Section("ekf", h.ekf, [](auto& w, EstimatorConfig& x) { VisitEstimator(w, x); });
  v.Section("kf", h.kf, [](auto& w, EstimatorConfig& x) { VisitEstimator(w, x); });
  v.Section("comfort_mpc", h.comfort_mpc,
            [](auto& w, ComfortMpcConfig& x) { VisitComfortMpc(w, x); });
  v.Section("flex_mpc", h.flex_mpc, [](auto& w, FlexMpcConfig& x) { VisitFlexMpc(w, x); });
  v.Section("forecast_sources", h.forecast_sources,
            [](auto& w, ForecastSourcesConfig& x) { VisitForecastSources(w, x); });
  // Written only when set, so houses without grid limits keep their JSON as it was.
  v.SectionUnlessDefault(
      "grid_limits", h.grid_limits, [](auto& w, GridLimitsConfig& x) { VisitGridLimits(w, x); },
      !h.grid_limits.windows.empty() ||
          h.grid_limits.max_locks_per_day != GridLimitsConfig{}.max_locks_per_day);
}

}  // namespace

HouseFileResult ParseHouseJson(const std::string& text) {
  HouseFileResult result;
  json document;
  try {
    document = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400
    result.problems.push_back({"", std::string("malformed JSON: ") + e.what()});
    return result;
  }
  if (!document.is_object()) {
    result.problems.push_back({"", "a house file must be a JSON object"});
    return result;
  }
  HouseConfig house;
  ReadActuationSection(&document, &house.actuation, &result.problems);
  Reader reader(document, "", &result.problems);
  VisitHouse(reader, house);
  reader.RejectUnknownKeys();
  if (result.problems.empty()) result.problems = ValidateHouse(house);
  if (result.problems.empty()) result.house = std::move(house);
  return result;
}

HouseFileResult LoadHouseFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    HouseFileResult result;
    result.problems.push_back({"", "cannot read house file '" + path + "'"});
    return result;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return ParseHouseJson(buffer.str());
}

FieldProblems ParseForecastSourcesJson(const std::string& text, ForecastSourcesConfig* config) {
  FieldProblems problems;
  json document;
  try {
    document = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400
    problems.push_back({"", std::string("malformed JSON: ") + e.what()});
    return problems;
  }
  if (!document.is_object()) {
    problems.push_back({"", "must be a JSON object"});
    return problems;
  }
  ForecastSourcesConfig parsed;
  Reader reader(document, "", &problems);
  VisitForecastSources(reader, parsed);
  reader.RejectUnknownKeys();
  if (problems.empty()) problems = ValidateForecastSources(parsed, "");
  if (problems.empty()) *config = std::move(parsed);
  return problems;
}

std::string ForecastSourcesToJson(const ForecastSourcesConfig& config) {
  json document = json::object();
  ForecastSourcesConfig copy = config;
  Writer writer(&document);
  VisitForecastSources(writer, copy);
  return document.dump();
}

std::string HouseToJson(const HouseConfig& house, int indent) {
  json document = json::object();
  HouseConfig copy = house;
  Writer writer(&document);
  VisitHouse(writer, copy);
  WriteActuationSection(house.actuation, &document);
  return document.dump(indent);
}

}  // namespace heatmpc
