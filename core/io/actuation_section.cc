#include "core/io/actuation_section.h"

#include <cmath>
#include <set>
#include <string>

namespace heatmpc {
namespace {

using nlohmann::json;

// Reads one object's fields and reports unknown ones, like house_file.cc's Reader.
class ObjectReader {
 public:
  ObjectReader(const json& object, std::string path, FieldProblems* problems)
      : object_(object), path_(std::move(path)), problems_(problems) {}

  void Number(const char* key, double& value) {
    const json* item = Find(key);
    if (item == nullptr) return;
    if (!item->is_number()) return Fail(path_ + "/" + key, "must be a number");
    value = item->get<double>();
    if (!std::isfinite(value)) Fail(path_ + "/" + key, "must be finite");
  }
  void Bool(const char* key, bool& value) {
    const json* item = Find(key);
    if (item == nullptr) return;
    if (!item->is_boolean()) return Fail(path_ + "/" + key, "must be true or false");
    value = item->get<bool>();
  }
  // "curve": [[outdoor_c, supply_c], ...]; required for the pump's own-curve profiles.
  void Curve(const char* key, std::vector<HeatingCurvePoint>& curve) {
    const json* item = Find(key);
    const std::string p = path_ + "/" + key;
    if (item == nullptr) return Fail(p, "is required");
    if (!item->is_array()) return Fail(p, "must be an array of [outdoor_c, supply_c] pairs");
    curve.clear();
    for (size_t i = 0; i < item->size(); ++i) {
      const json& point = (*item)[i];
      const std::string pi = p + "/" + std::to_string(i);
      if (!point.is_array() || point.size() != 2) {
        Fail(pi, "must be a pair [outdoor_c, supply_c]");
        continue;
      }
      HeatingCurvePoint c;
      bool ok = true;
      for (int k = 0; k < 2; ++k) {
        if (!point[k].is_number()) {
          Fail(pi + "/" + std::to_string(k), "must be a number");
          ok = false;
        }
      }
      if (!ok) continue;
      c.outdoor_c = point[0].get<double>();
      c.supply_c = point[1].get<double>();
      curve.push_back(c);
    }
  }
  // The "profile" string, required.
  std::string Profile() {
    const json* item = Find("profile");
    if (item == nullptr) {
      Fail(path_ + "/profile", "is required");
      return "";
    }
    if (!item->is_string()) {
      Fail(path_ + "/profile", "must be a string");
      return "";
    }
    return item->get<std::string>();
  }
  void Fail(const std::string& path, const std::string& message) {
    problems_->push_back({path, message});
  }
  void RejectUnknownKeys() {
    for (auto it = object_.begin(); it != object_.end(); ++it) {
      if (!it.key().empty() && it.key()[0] == '_') continue;  // comments
      if (!seen_.count(it.key())) problems_->push_back({path_ + "/" + it.key(), "unknown field"});
    }
  }
  const std::string& path() const { return path_; }

 private:
  const json* Find(const char* key) {
    seen_.insert(key);
    auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  const json& object_;
  std::string path_;
  FieldProblems* problems_;
  std::set<std::string> seen_;
};

void ReadValves(ObjectReader& r, ActuationConfig* a) {
  const std::string profile = r.Profile();
  if (profile == "relays") {
    a->valves = ValveActuation::kRelays;
  } else if (profile == "room_thermostats") {
    a->valves = ValveActuation::kRoomThermostats;
    RoomThermostatActuationConfig& t = a->room_thermostats;
    r.Number("shift_k", t.shift_k);
    r.Number("deadband_k", t.deadband_k);
    r.Number("target_min_c", t.target_min_c);
    r.Number("target_max_c", t.target_max_c);
  } else if (!profile.empty()) {
    r.Fail(r.path() + "/profile", "must be \"relays\" or \"room_thermostats\"");
  }
}

void ReadHeatPump(ObjectReader& r, ActuationConfig* a) {
  const std::string profile = r.Profile();
  if (profile == "supply_setpoint") {
    a->heat_pump = HeatPumpActuation::kSupplySetpoint;
  } else if (profile == "heating_curve_offset") {
    a->heat_pump = HeatPumpActuation::kHeatingCurveOffset;
    r.Curve("curve", a->heating_curve);
    r.Number("offset_min_k", a->curve_offset.offset_min_k);
    r.Number("offset_max_k", a->curve_offset.offset_max_k);
    r.Number("offset_step_k", a->curve_offset.offset_step_k);
  } else if (profile == "sg_ready") {
    a->heat_pump = HeatPumpActuation::kSgReady;
    r.Curve("curve", a->heating_curve);
    r.Number("state3_boost_k", a->sg_ready.state3_boost_k);
    r.Number("state4_boost_k", a->sg_ready.state4_boost_k);
    r.Bool("lock_allowed", a->sg_ready.lock_allowed);
    r.Bool("state4_allowed", a->sg_ready.state4_allowed);
  } else if (profile == "enable_relay") {
    a->heat_pump = HeatPumpActuation::kEnableRelay;
    r.Curve("curve", a->heating_curve);
  } else if (!profile.empty()) {
    r.Fail(r.path() + "/profile",
           "must be \"supply_setpoint\", \"heating_curve_offset\", \"sg_ready\" or "
           "\"enable_relay\"");
  }
}

json CurveJson(const std::vector<HeatingCurvePoint>& curve) {
  json out = json::array();
  for (const HeatingCurvePoint& p : curve) out.push_back(json::array({p.outdoor_c, p.supply_c}));
  return out;
}

bool IsDefault(const ActuationConfig& a) {
  const FollowingConfig f;
  return a.valves == ValveActuation::kRelays && a.heat_pump == HeatPumpActuation::kSupplySetpoint &&
         a.following.not_following_after_s == f.not_following_after_s &&
         a.following.supply_tolerance_k == f.supply_tolerance_k;
}

}  // namespace

void ReadActuationSection(json* document, ActuationConfig* config, FieldProblems* problems) {
  auto found = document->find("actuation");
  if (found == document->end()) return;
  const json section = std::move(*found);
  document->erase("actuation");
  if (!section.is_object()) {
    problems->push_back({"/actuation", "must be an object"});
    return;
  }
  ActuationConfig a;
  auto part = [&](const char* key, auto read) {
    auto it = section.find(key);
    if (it == section.end()) return;
    const std::string path = std::string("/actuation/") + key;
    if (!it->is_object()) {
      problems->push_back({path, "must be an object"});
      return;
    }
    ObjectReader inner(*it, path, problems);
    read(inner);
    inner.RejectUnknownKeys();
  };
  part("valves", [&](ObjectReader& r) { ReadValves(r, &a); });
  part("heat_pump", [&](ObjectReader& r) { ReadHeatPump(r, &a); });
  part("following", [&](ObjectReader& r) {
    r.Number("not_following_after_s", a.following.not_following_after_s);
    r.Number("supply_tolerance_k", a.following.supply_tolerance_k);
  });
  for (auto it = section.begin(); it != section.end(); ++it) {
    const std::string& key = it.key();
    if (!key.empty() && key[0] == '_') continue;
    if (key != "valves" && key != "heat_pump" && key != "following") {
      problems->push_back({"/actuation/" + key, "unknown field"});
    }
  }
  *config = std::move(a);
}

void WriteActuationSection(const ActuationConfig& a, json* document) {
  if (IsDefault(a)) return;
  json section = json::object();
  json valves = {{"profile", ValveActuationName(a.valves)}};
  if (a.valves == ValveActuation::kRoomThermostats) {
    valves["shift_k"] = a.room_thermostats.shift_k;
    valves["deadband_k"] = a.room_thermostats.deadband_k;
    valves["target_min_c"] = a.room_thermostats.target_min_c;
    valves["target_max_c"] = a.room_thermostats.target_max_c;
  }
  section["valves"] = std::move(valves);
  json pump = {{"profile", HeatPumpActuationName(a.heat_pump)}};
  if (a.heat_pump != HeatPumpActuation::kSupplySetpoint) pump["curve"] = CurveJson(a.heating_curve);
  if (a.heat_pump == HeatPumpActuation::kHeatingCurveOffset) {
    pump["offset_min_k"] = a.curve_offset.offset_min_k;
    pump["offset_max_k"] = a.curve_offset.offset_max_k;
    pump["offset_step_k"] = a.curve_offset.offset_step_k;
  } else if (a.heat_pump == HeatPumpActuation::kSgReady) {
    pump["state3_boost_k"] = a.sg_ready.state3_boost_k;
    pump["state4_boost_k"] = a.sg_ready.state4_boost_k;
    pump["lock_allowed"] = a.sg_ready.lock_allowed;
    pump["state4_allowed"] = a.sg_ready.state4_allowed;
  }
  section["heat_pump"] = std::move(pump);
  section["following"] = {{"not_following_after_s", a.following.not_following_after_s},
                          {"supply_tolerance_k", a.following.supply_tolerance_k}};
  (*document)["actuation"] = std::move(section);
}

}  // namespace heatmpc
