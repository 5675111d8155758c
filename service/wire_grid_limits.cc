#include "service/wire_grid_limits.h"

#include <cmath>

#include "core/common/time.h"
#include "core/control/grid_limits.h"

namespace heatmpc::service {

using nlohmann::json;

namespace {

Status Bad(const std::string& field, const std::string& message) {
  return InvalidArgument(message).WithReason("invalid").WithField(field);
}

// ValidateGridLimitIntervals names the struct's fields; the body's are from/to.
std::string WireField(std::string path) {
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"/to_s", "/to"}, {"/from_s", "/from"}}) {
    if (path.size() >= from.size() &&
        path.compare(path.size() - from.size(), from.size(), from) == 0) {
      path.replace(path.size() - from.size(), from.size(), to);
    }
  }
  return path;
}

}  // namespace

Status ParseGridLimits(const json& body, const HouseConfig& house,
                       std::vector<GridLimitInterval>* intervals) {
  if (!body.is_object()) return Bad("", "the body must be an object {\"intervals\": [...]}");
  for (const auto& [key, value] : body.items()) {
    if (key != "intervals") return Bad("/" + key, "unknown field");
  }
  auto list = body.find("intervals");
  if (list == body.end()) return Bad("/intervals", "missing (an empty list clears them)");
  if (!list->is_array()) return Bad("/intervals", "must be an array");
  std::vector<GridLimitInterval> parsed;
  for (size_t i = 0; i < list->size(); ++i) {
    const json& item = (*list)[i];
    const std::string at = "/intervals/" + std::to_string(i);
    if (!item.is_object()) return Bad(at, "must be an object with from, to and lock or a cap");
    for (const auto& [key, value] : item.items()) {
      if (key != "from" && key != "to" && key != "lock" && key != "electric_power_max_w") {
        return Bad(at + "/" + key, "unknown field");
      }
    }
    GridLimitInterval g;
    for (const char* key : {"from", "to"}) {
      auto t = item.find(key);
      if (t == item.end()) return Bad(at + "/" + key, "missing");
      if (!t->is_string()) return Bad(at + "/" + key, "must be an ISO-8601 time string");
      std::optional<int64_t> s = ParseTime(t->get<std::string>());
      if (!s) return Bad(at + "/" + key, "not an ISO-8601 time");
      (std::string(key) == "from" ? g.from_s : g.to_s) = *s;
    }
    if (g.to_s <= g.from_s) return Bad(at + "/to", "must be after from");
    const bool has_lock = item.contains("lock");
    const bool has_cap = item.contains("electric_power_max_w");
    if (has_lock == has_cap) {
      return Bad(at, "give either \"lock\": true or \"electric_power_max_w\" (a cap)");
    }
    if (has_lock) {
      if (!item["lock"].is_boolean() || !item["lock"].get<bool>()) {
        return Bad(at + "/lock", "must be true (omit the interval for no lock)");
      }
      g.lock = true;
    } else {
      const json& cap = item["electric_power_max_w"];
      if (!cap.is_number()) return Bad(at + "/electric_power_max_w", "must be a number, W");
      g.electric_power_max_w = cap.get<double>();
      if (!std::isfinite(g.electric_power_max_w) || g.electric_power_max_w <= 0.0 ||
          g.electric_power_max_w > 100000.0) {
        return Bad(at + "/electric_power_max_w",
                   "must be in (0, 100000] W (a cap of 0 W is a lock: send \"lock\": true)");
      }
    }
    parsed.push_back(g);
  }
  const FieldProblems problems =
      ValidateGridLimitIntervals(parsed, house.grid_limits, "/intervals");
  if (!problems.empty()) return Bad(WireField(problems.front().path), problems.front().message);
  *intervals = std::move(parsed);
  return Status::Ok();
}

json GridLimitIntervalsJson(const std::vector<GridLimitInterval>& intervals) {
  json list = json::array();
  for (const GridLimitInterval& g : intervals) {
    json item = {{"from", FormatTime(g.from_s)}, {"to", FormatTime(g.to_s)}};
    if (g.lock) {
      item["lock"] = true;
    } else {
      item["electric_power_max_w"] = g.electric_power_max_w;
    }
    list.push_back(std::move(item));
  }
  return list;
}

// The grid limits in force from the house's clock for 48 h (the house file's windows and
// the pushed intervals) and the pushed ones as set.
json GridLimitsResourceJson(const HouseSnapshot& s, const HouseConfig& house) {
  const int64_t from_s = s.last_step_s > 0 ? s.last_step_s : s.last_measurement_s;
  return {{"pushed", GridLimitIntervalsJson(s.grid_limits_pushed)},
          {"in_force_next_48h",
           GridLimitIntervalsJson(MergeGridLimits(house.grid_limits, s.grid_limits_pushed, from_s,
                                                  from_s + 48 * 3600))},
          {"from", from_s > 0 ? json(FormatTime(from_s)) : json(nullptr)},
          {"max_locks_per_day", house.grid_limits.max_locks_per_day}};
}

}  // namespace heatmpc::service
