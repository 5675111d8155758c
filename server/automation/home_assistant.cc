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
    c["current_temperature_template"] = "{{ value_json.rooms[" + key + "].temperature_c }}";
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
           "{{ value_json.rooms[" + key + "].temperature_c }}", "temperature", "°C", "measurement");
    Sensor(id + "_floor_temperature", name + " floor temperature (estimated)", "state",
           "{{ value_json.rooms[" + key + "].floor_temperature_c }}", "temperature", "°C",
           "measurement");
    BinarySensor(id + "_valve", name + " valve", "setpoints",
                 "{{ 'ON' if value_json.valves_open[" + key + "] else 'OFF' }}", "opening");
  }

  void House() {
    BinarySensor("heat_pump", "Heat pump", "setpoints",
                 "{{ 'ON' if value_json.heat_pump_on else 'OFF' }}", "running");
    Sensor("supply_temperature", "Supply temperature setpoint", "setpoints",
           "{{ value_json.supply_temperature_c }}", "temperature", "°C", "measurement");
    Sensor("mean_room_temperature", "Mean room temperature (estimated)", "state",
           "{{ value_json.mean_room_temperature_c }}", "temperature", "°C", "measurement");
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
    Sensor("step_source", "Control step source", "step", "{{ value_json.source }}", nullptr,
           nullptr, nullptr, true);
    // A Home Assistant state holds at most 255 characters.
    Sensor("step_reason", "Control step reason", "step",
           "{{ (value_json.reason or 'none')[:255] }}", nullptr, nullptr, nullptr, true);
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
