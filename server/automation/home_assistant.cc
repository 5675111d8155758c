#include "server/automation/home_assistant.h"

#include <cctype>

namespace heatmpc::cli {
namespace {

using nlohmann::json;

// A Jinja string literal holding text ('0.1' -> '0.1', quotes and backslashes escaped).
std::string JinjaString(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'' || c == '\\') out += '\\';
    out += c;
  }
  return out + "'";
}

// Before any room temperature the estimates are the filter's start values (20 C), not the
// house: the sensors read None, which Home Assistant shows as unknown.
constexpr const char* kMeasuredElseNone = " if value_json.last_room_measurement else None }}";

class Builder {
 public:
  Builder(const HouseConfig& house, const MqttTopics& topics, const std::string& discovery_prefix,
          const std::string& version)
      : house_(house), topics_(topics), discovery_prefix_(discovery_prefix) {
    node_ = "heatmpc_" + DiscoveryId(house.id);
    device_ = {{"identifiers", json::array({node_})},
               {"name", house.name.empty() ? "heatmpc " + house.id : house.name},
               {"manufacturer", "heatmpc"},
               {"model", "hierarchical MPC heating controller"},
               {"sw_version", version}};
    origin_ = {{"name", "heatmpc"}, {"sw_version", version}};
  }

  std::string Topic(const std::string& leaf) const { return topics_.House(house_.id, leaf); }

  // The fields every entity has; object is unique within the house.
  json Base(const std::string& object, const std::string& name) const {
    return {{"name", name},
            {"unique_id", node_ + "_" + object},
            {"availability_topic", topics_.Availability()},
            {"payload_available", "online"},
            {"payload_not_available", "offline"},
            {"device", device_},
            {"origin", origin_},
            {"qos", 1}};
  }

  void Add(const std::string& component, const std::string& object, json payload) {
    messages_.push_back(
        {discovery_prefix_ + "/" + component + "/" + node_ + "/" + object + "/config",
         std::move(payload)});
  }

  void Sensor(const std::string& object, const std::string& name, const std::string& leaf,
              const std::string& value_template, const char* device_class, const char* unit,
              const char* state_class, bool diagnostic = false) {
    json p = Base(object, name);
    p["state_topic"] = Topic(leaf);
    p["value_template"] = value_template;
    if (device_class) p["device_class"] = device_class;
    if (unit) p["unit_of_measurement"] = unit;
    if (state_class) p["state_class"] = state_class;
    if (diagnostic) p["entity_category"] = "diagnostic";
    Add("sensor", object, std::move(p));
  }

  void BinarySensor(const std::string& object, const std::string& name, const std::string& leaf,
                    const std::string& value_template, const char* device_class) {
    json p = Base(object, name);
    p["state_topic"] = Topic(leaf);
    p["value_template"] = value_template;
    p["payload_on"] = "ON";
    p["payload_off"] = "OFF";
    p["device_class"] = device_class;
    Add("binary_sensor", object, std::move(p));
  }

  void Room(const RoomConfig& room) {
    const std::string id = DiscoveryId(room.id);
    const std::string key = JinjaString(room.id);
    const std::string name = room.name.empty() ? "Room " + room.id : room.name;
    json c = Base(id + "_climate", name);
    c["modes"] = json::array({"heat"});
    // heatmpc always heats; the mode is not settable, so its state is a constant.
    c["mode_state_topic"] = Topic("references");
    c["mode_state_template"] = "heat";
    c["temperature_command_topic"] = topics_.RoomReferenceSet(house_.id, room.id);
    c["temperature_state_topic"] = Topic("references");
    c["temperature_state_template"] = "{{ value_json.rooms[" + key + "] }}";
    c["current_temperature_topic"] = Topic("state");
    c["current_temperature_template"] =
        "{{ value_json.rooms[" + key + "].temperature_c" + kMeasuredElseNone;
    c["action_topic"] = Topic("setpoints");
    c["action_template"] = "{{ 'heating' if value_json.heat_pump_on and value_json.valves_open[" +
                           key + "] else 'idle' }}";
    c["min_temp"] = house_.comfort.reference_min_c;
    c["max_temp"] = house_.comfort.reference_max_c;
    c["temp_step"] = 0.5;
    c["precision"] = 0.1;
    c["temperature_unit"] = "C";
    c["optimistic"] = false;
    Add("climate", id + "_climate", std::move(c));
    Sensor(id + "_temperature", name + " temperature (estimated)", "state",
           "{{ value_json.rooms[" + key + "].temperature_c" + kMeasuredElseNone, "temperature",
           "°C", "measurement");
    Sensor(id + "_floor_temperature", name + " floor temperature (estimated)", "state",
           "{{ value_json.rooms[" + key + "].floor_temperature_c" + kMeasuredElseNone,
           "temperature", "°C", "measurement");
    // The room's output as the actuation block carries it (P/H/setpoints .actuation.valves),
    // the entity a blueprint forwards to the room's relay or thermostat.
    const std::string valves = "value_json.actuation.valves";
    if (house_.actuation.valves == ValveActuation::kRelays) {
      BinarySensor(id + "_relay_command", name + " relay (command)", "setpoints",
                   "{{ ('ON' if " + valves + ".rooms[" + key + "].on else 'OFF') if " + valves +
                       ".profile == 'relays' else None }}",
                   "opening");
    } else {
      Sensor(id + "_thermostat_target_command", name + " thermostat target (command)", "setpoints",
             "{{ " + valves + ".rooms[" + key + "].target_c if " + valves +
                 ".profile == 'room_thermostats' else None }}",
             "temperature", "°C", "measurement");
    }
    BinarySensor(id + "_valve", name + " valve", "setpoints",
                 "{{ 'ON' if value_json.valves_open[" + key + "] else 'OFF' }}", "opening");
  }

  void House() {
    BinarySensor("heat_pump", "Heat pump", "setpoints",
                 "{{ 'ON' if value_json.heat_pump_on else 'OFF' }}", "running");
    Sensor("supply_temperature", "Supply temperature setpoint", "setpoints",
           "{{ value_json.supply_temperature_c }}", "temperature", "°C", "measurement");
    Sensor("mean_room_temperature", "Mean room temperature (estimated)", "state",
           std::string("{{ value_json.mean_room_temperature_c") + kMeasuredElseNone, "temperature",
           "°C", "measurement");
    HeatPumpCommands();
    ModeSelect();
    // Did the house follow its commands (docs/installation.md)? On: an actuator has not
    // followed for actuation.following.not_following_after_s; the reason is the diagnostic.
    BinarySensor("not_following", "Not following commands", "setpoints",
                 "{{ 'ON' if value_json.following is defined and value_json.following.status == "
                 "'not_following' else 'OFF' }}",
                 "problem");
    Sensor("not_following_reason", "Not following: why", "setpoints",
           "{{ (value_json.following.actuators | map(attribute='reason') | join('; ')) if "
           "value_json.following is defined and value_json.following.actuators else 'following' "
           "}}",
           nullptr, nullptr, nullptr, true);
    const std::string first = "value_json.points[0]";
    const std::string none = " if value_json.points | length > 0 else None }}";
    Sensor("planned_heat_power", "Planned heat power this hour", "budget",
           "{{ " + first + ".heat_power_w" + none, "power", "W", "measurement");
    Sensor("planned_electric_power", "Planned electric power this hour", "budget",
           "{{ " + first + ".electric_power_w" + none, "power", "W", "measurement");
    Sensor("price", "Electricity price this hour", "budget",
           "{{ " + first + ".price_dkk_per_kwh" + none, nullptr, "DKK/kWh", "measurement");
    Sensor(
        "planned_cost", "Planned cost, next 24 h", "budget",
        "{{ value_json.expected_cost_dkk if value_json.expected_cost_dkk is defined else None }}",
        "monetary", "DKK", nullptr);
    Sensor("energy_today", "Heat-pump electricity today", "kpis", "{{ value_json.energy_kwh }}",
           "energy", "kWh", "total_increasing");
    Sensor("cost_today", "Electricity cost today", "kpis", "{{ value_json.cost_dkk }}", "monetary",
           "DKK", "total");
    Sensor("discomfort_today", "Discomfort today", "kpis", "{{ value_json.discomfort_kh }}",
           nullptr, "K·h", "total_increasing");
    // Against the thermostat estimate (docs/kpis.md, "The thermostat estimate"): None while
    // the day has no hour with weather data.
    Sensor("savings_today", "Saved against a thermostat today (estimate)", "kpis",
           "{{ value_json.thermostat_estimate.savings_dkk if value_json.thermostat_estimate "
           "else None }}",
           "monetary", "DKK", "total");
    Sensor("step_source", "Control step source", "step", "{{ value_json.source }}", nullptr,
           nullptr, nullptr, true);
    // A Home Assistant state holds at most 255 characters.
    Sensor("step_reason", "Control step reason", "step",
           "{{ (value_json.reason or 'none')[:255] }}", nullptr, nullptr, nullptr, true);
  }

  // The heat pump's outputs in the house's profile (P/H/setpoints .actuation.heat_pump): each
  // reads None (unknown) while the block is of another profile.
  void HeatPumpCommands() {
    const std::string hp = "value_json.actuation.heat_pump";
    auto when = [&](const char* profile) {
      return std::string(" if ") + hp + ".profile == '" + profile + "' else None }}";
    };
    auto on_off = [&](const std::string& field) {
      return "{{ ('ON' if " + hp + "." + field + " else 'OFF')";
    };
    switch (house_.actuation.heat_pump) {
      case HeatPumpActuation::kSupplySetpoint:
        BinarySensor("heat_pump_enable_command", "Heat pump enable (command)", "setpoints",
                     on_off("on") + when("supply_setpoint"), "running");
        Sensor("supply_temperature_command", "Supply temperature (command)", "setpoints",
               "{{ " + hp + ".supply_temperature_c" + when("supply_setpoint"), "temperature", "°C",
               "measurement");
        break;
      case HeatPumpActuation::kHeatingCurveOffset:
        // An offset is a temperature difference: no device class (Home Assistant would
        // convert K as an absolute temperature).
        Sensor("curve_offset_command", "Heating curve offset (command)", "setpoints",
               "{{ " + hp + ".offset_k" + when("heating_curve_offset"), nullptr, "K",
               "measurement");
        Sensor("curve_supply_command", "Heating curve supply (command)", "setpoints",
               "{{ " + hp + ".curve_supply_c" + when("heating_curve_offset"), "temperature", "°C",
               "measurement");
        break;
      case HeatPumpActuation::kSgReady: {
        json p = Base("sg_ready_state_command", "SG-Ready state (command)");
        p["state_topic"] = Topic("setpoints");
        p["value_template"] = "{{ " + hp + ".state | string" + when("sg_ready");
        p["device_class"] = "enum";
        p["options"] = json::array({"1", "2", "3", "4"});
        Add("sensor", "sg_ready_state_command", std::move(p));
        BinarySensor("sg_ready_relay_1_command", "SG-Ready relay 1 (command)", "setpoints",
                     on_off("relay_1") + when("sg_ready"), "power");
        BinarySensor("sg_ready_relay_2_command", "SG-Ready relay 2 (command)", "setpoints",
                     on_off("relay_2") + when("sg_ready"), "power");
        break;
      }
      case HeatPumpActuation::kEnableRelay:
        BinarySensor("heat_pump_enable_command", "Heat pump enable (command)", "setpoints",
                     on_off("on") + when("enable_relay"), "running");
        break;
    }
  }

  // Shadow or active (docs/identification.md): selecting publishes the option on
  // P/H/mode/set, the same service call as PUT .../mode.
  void ModeSelect() {
    json p = Base("mode", "Control mode");
    p["command_topic"] = Topic("mode/set");
    p["state_topic"] = Topic("setpoints");
    p["value_template"] = "{{ 'shadow' if value_json.advisory else 'active' }}";
    p["options"] = json::array({"shadow", "active"});
    p["retain"] = false;  // a retained command is refused (replayed at every subscription)
    p["optimistic"] = false;
    Add("select", "mode", std::move(p));
  }

  std::vector<DiscoveryMessage> Take() { return std::move(messages_); }

 private:
  const HouseConfig& house_;
  const MqttTopics& topics_;
  const std::string discovery_prefix_;
  std::string node_;
  json device_;
  json origin_;
  std::vector<DiscoveryMessage> messages_;
};

}  // namespace

std::string DiscoveryId(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    out += ok ? c : '_';
  }
  return out.empty() ? "_" : out;
}

std::vector<DiscoveryMessage> HomeAssistantDiscovery(const HouseConfig& house,
                                                     const MqttTopics& topics,
                                                     const std::string& discovery_prefix,
                                                     const std::string& version) {
  Builder builder(house, topics, discovery_prefix, version);
  for (const RoomConfig& room : house.rooms) builder.Room(room);
  builder.House();
  return builder.Take();
}

}  // namespace heatmpc::cli
