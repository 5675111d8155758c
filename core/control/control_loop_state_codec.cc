// Text form of ControlLoopState: one "key value..." line per field, doubles as C99 hex
// floats so that decoding gives back the same bits, strings percent-escaped.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "core/control/control_loop.h"

namespace heatmpc {
namespace {

std::string Hex(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%a", v);
  return buffer;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c <= ' ' || c == '%' || c >= 0x7f) {
      char buffer[4];
      std::snprintf(buffer, sizeof buffer, "%%%02X", c);
      out += buffer;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out.empty() ? "%" : out;  // a lone % stands for the empty string
}

bool Unescape(const std::string& s, std::string* out) {
  out->clear();
  if (s == "%") return true;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      *out += s[i];
      continue;
    }
    if (i + 2 >= s.size()) return false;
    *out += static_cast<char>(std::strtol(s.substr(i + 1, 2).c_str(), nullptr, 16));
    i += 2;
  }
  return true;
}

bool ParseDouble(std::istream& in, double* v) {
  std::string token;
  if (!(in >> token)) return false;
  char* end = nullptr;
  *v = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0' && std::isfinite(*v);
}

std::string EncodeSetpoints(const Setpoints& s) {
  std::string valves;
  for (bool v : s.valves_open) valves += v ? '1' : '0';
  return std::to_string(s.time_s) + " " + std::to_string(s.valid_until_s) + " " +
         (s.heat_pump_on ? "1" : "0") + " " + Hex(s.supply_temperature_k) + " " +
         (valves.empty() ? "-" : valves) + " " + std::to_string(static_cast<int>(s.source)) + " " +
         Escape(s.reason) + " " + (s.stale ? "1" : "0") + " " + Hex(s.solve_time_ms);
}

bool DecodeSetpoints(std::istream& in, Setpoints* s) {
  int on = 0, source = 0, stale = 0;
  std::string valves, reason;
  if (!(in >> s->time_s >> s->valid_until_s >> on) || !ParseDouble(in, &s->supply_temperature_k) ||
      !(in >> valves >> source >> reason >> stale) || !ParseDouble(in, &s->solve_time_ms)) {
    return false;
  }
  if (source < 0 || source > static_cast<int>(SetpointSource::kExcitation)) return false;
  s->heat_pump_on = on == 1;
  s->stale = stale == 1;
  s->source = static_cast<SetpointSource>(source);
  s->valves_open.clear();
  if (valves != "-") {
    for (char c : valves) {
      if (c != '0' && c != '1') return false;
      s->valves_open.push_back(c == '1');
    }
  }
  return Unescape(reason, &s->reason);
}

}  // namespace

std::string EncodeControlLoopState(const ControlLoopState& s) {
  std::ostringstream out;
  out << "heatmpc-control-loop v3\n";
  out << "last_step_s " << s.last_step_s << "\n";
  out << "last_hourly_s " << s.last_hourly_s << "\n";
  out << "ekf " << EncodeEstimatorState(s.ekf) << "\n";
  out << "kf " << EncodeEstimatorState(s.kf) << "\n";
  // 0 stands for "never switched" (v2 wrote it that way; no switch happens at the epoch).
  out << "heat_pump " << (s.heat_pump_on ? 1 : 0) << " " << s.heat_pump_switched_s.value_or(0)
      << "\n";
  out << "last_setpoints " << EncodeSetpoints(s.last_setpoints) << "\n";
  out << "last_measurement_s " << s.last_measurement_s << "\n";
  out << "hour_heat " << Hex(s.hour_heat_j) << " " << Hex(s.hour_heat_s) << "\n";
  if (s.plan) {
    const BudgetPlan& p = *s.plan;
    out << "plan " << p.computed_at_s << " " << Hex(p.time_step_s) << " " << Hex(p.energy_cost_dkk)
        << " " << Hex(p.tracking_cost_dkk) << " " << Hex(p.mean_reference_k) << " "
        << static_cast<int>(p.outcome) << " " << Hex(p.solve_time_ms) << " " << Escape(p.source)
        << " " << p.points.size() << " " << Hex(p.baseline_energy_kwh) << " "
        << Hex(p.baseline_cost_dkk) << "\n";
    // Export (states written before export prices have none of these lines).
    const bool exports = p.export_income_dkk != 0.0 ||
                         std::any_of(p.points.begin(), p.points.end(), [](const BudgetPoint& b) {
                           return b.export_price_dkk_per_kwh != 0.0 || b.export_power_w != 0.0;
                         });
    if (exports) out << "plan_export " << Hex(p.export_income_dkk) << "\n";
    for (const BudgetPoint& b : p.points) {
      out << "point " << b.time_s << " " << Hex(b.heat_power_w) << " " << Hex(b.electric_power_w)
          << " " << Hex(b.grid_power_w) << " " << Hex(b.pv_power_w) << " "
          << (b.heat_pump_on ? 1 : 0) << " " << Hex(b.price_dkk_per_kwh) << " "
          << Hex(b.mean_room_temperature_k) << " " << Hex(b.mean_floor_temperature_k);
      // The per-room plan's heat per room, when there is one (older states end here).
      if (!b.room_heat_power_w.empty()) {
        out << " " << b.room_heat_power_w.size();
        for (double q : b.room_heat_power_w) out << " " << Hex(q);
      }
      out << "\n";
      if (exports) {
        out << "point_export " << Hex(b.export_power_w) << " " << Hex(b.export_price_dkk_per_kwh)
            << "\n";
      }
    }
  }
  // Did the house follow (core/control/following.h): one line per actuator judged so far.
  for (const ActuatorFollowing& a : s.following.actuators) {
    out << "following " << Escape(a.actuator) << " " << (a.mismatch_since_s ? 1 : 0) << " "
        << a.mismatch_since_s.value_or(0) << " " << (a.not_following ? 1 : 0) << " "
        << (a.observed_open ? (*a.observed_open ? 1 : 0) : -1) << " " << Escape(a.reason) << " "
        << a.mismatch_s << " " << (a.last_sample_s ? 1 : 0) << " " << a.last_sample_s.value_or(0)
        << " " << (a.last_running_s ? 1 : 0) << " " << a.last_running_s.value_or(0) << "\n";
  }
  out << "end\n";
  return out.str();
}

StatusOr<ControlLoopState> DecodeControlLoopState(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  // v2 (the first release) differs only in the plan line: a proven flag where v3 has the
  // outcome, and a reason string after the source.
  if (!std::getline(in, line) ||
      (line != "heatmpc-control-loop v2" && line != "heatmpc-control-loop v3")) {
    return InvalidArgument("control loop state: unknown format");
  }
  const bool v2 = line == "heatmpc-control-loop v2";
  ControlLoopState s;
  bool ended = false;
  size_t expected_points = 0;
  auto bad = [](const std::string& key) {
    return InvalidArgument("control loop state: bad '" + key + "' line");
  };
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    if (key == "end") {
      ended = true;
      break;
    } else if (key == "last_step_s") {
      if (!(fields >> s.last_step_s)) return bad(key);
    } else if (key == "last_hourly_s") {
      if (!(fields >> s.last_hourly_s)) return bad(key);
    } else if (key == "ekf" || key == "kf") {
      std::string rest;
      std::getline(fields, rest);
      StatusOr<EstimatorState> e = DecodeEstimatorState(rest);
      if (!e.ok()) return bad(key);
      (key == "ekf" ? s.ekf : s.kf) = *e;
    } else if (key == "heat_pump") {
      int on = 0;
      int64_t switched_s = 0;
      if (!(fields >> on >> switched_s)) return bad(key);
      s.heat_pump_on = on == 1;
      if (switched_s != 0) s.heat_pump_switched_s = switched_s;
    } else if (key == "last_setpoints") {
      if (!DecodeSetpoints(fields, &s.last_setpoints)) return bad(key);
    } else if (key == "last_measurement_s") {
      if (!(fields >> s.last_measurement_s)) return bad(key);
    } else if (key == "hour_heat") {
      if (!ParseDouble(fields, &s.hour_heat_j) || !ParseDouble(fields, &s.hour_heat_s)) {
        return bad(key);
      }
    } else if (key == "plan") {
      BudgetPlan p;
      int outcome = 0;
      std::string source, reason;
      if (!(fields >> p.computed_at_s) || !ParseDouble(fields, &p.time_step_s) ||
          !ParseDouble(fields, &p.energy_cost_dkk) || !ParseDouble(fields, &p.tracking_cost_dkk) ||
          !ParseDouble(fields, &p.mean_reference_k) || !(fields >> outcome) ||
          !ParseDouble(fields, &p.solve_time_ms) || !(fields >> source) ||
          (v2 && !(fields >> reason)) || !(fields >> expected_points) ||
          !Unescape(source, &p.source) || expected_points > 100000 ||
          (!v2 && (!ParseDouble(fields, &p.baseline_energy_kwh) ||
                   !ParseDouble(fields, &p.baseline_cost_dkk)))) {
        return bad(key);
      }
      if (v2) {
        p.outcome = outcome == 1 ? SolveOutcome::kOptimal : SolveOutcome::kBudgetReached;
      } else if (outcome >= 0 && outcome <= static_cast<int>(SolveOutcome::kNotConverged)) {
        p.outcome = static_cast<SolveOutcome>(outcome);
      } else {
        return bad(key);
      }
      s.plan = std::move(p);
    } else if (key == "plan_export") {
      if (!s.plan || !ParseDouble(fields, &s.plan->export_income_dkk)) return bad(key);
    } else if (key == "point_export") {
      if (!s.plan || s.plan->points.empty() ||
          !ParseDouble(fields, &s.plan->points.back().export_power_w) ||
          !ParseDouble(fields, &s.plan->points.back().export_price_dkk_per_kwh)) {
        return bad(key);
      }
    } else if (key == "point") {
      if (!s.plan) return bad(key);
      BudgetPoint b;
      int on = 0;
      if (!(fields >> b.time_s) || !ParseDouble(fields, &b.heat_power_w) ||
          !ParseDouble(fields, &b.electric_power_w) || !ParseDouble(fields, &b.grid_power_w) ||
          !ParseDouble(fields, &b.pv_power_w) || !(fields >> on) ||
          !ParseDouble(fields, &b.price_dkk_per_kwh) ||
          !ParseDouble(fields, &b.mean_room_temperature_k) ||
          !ParseDouble(fields, &b.mean_floor_temperature_k)) {
        return bad(key);
      }
      size_t room_count = 0;
      if (fields >> room_count) {
        if (room_count > 10000) return bad(key);
        b.room_heat_power_w.resize(room_count);
        for (double& q : b.room_heat_power_w) {
          if (!ParseDouble(fields, &q)) return bad(key);
        }
      }
      b.heat_pump_on = on == 1;
      s.plan->points.push_back(b);
    } else if (key == "following") {
      ActuatorFollowing a;
      std::string name, reason;
      int has_since = 0, not_following = 0, observed = -1;
      int64_t since_s = 0;
      if (!(fields >> name >> has_since >> since_s >> not_following >> observed >> reason) ||
          !Unescape(name, &a.actuator) || !Unescape(reason, &a.reason) || observed < -1 ||
          observed > 1) {
        return bad(key);
      }
      // A valve's added-up mismatch and its last sample (states written before they were
      // kept end at the reason: the time told otherwise then counts from the next sample).
      int64_t mismatch_s = 0, last_s = 0;
      int has_last = 0;
      if (fields >> mismatch_s) {
        if (!(fields >> has_last >> last_s) || mismatch_s < 0 || has_last < 0 || has_last > 1) {
          return bad(key);
        }
        a.mismatch_s = mismatch_s;
        if (has_last == 1) a.last_sample_s = last_s;
        int has_running = 0;
        int64_t running_s = 0;
        if (fields >> has_running) {
          if (!(fields >> running_s) || has_running < 0 || has_running > 1) return bad(key);
          if (has_running == 1) a.last_running_s = running_s;
        }
      }
      if (has_since == 1) a.mismatch_since_s = since_s;
      a.not_following = not_following == 1;
      if (observed >= 0) a.observed_open = observed == 1;
      s.following.actuators.push_back(std::move(a));
    } else {
      return InvalidArgument("control loop state: unknown line '" + key + "'");
    }
  }
  if (!ended) return InvalidArgument("control loop state: truncated");
  if (s.plan && s.plan->points.size() != expected_points) {
    return InvalidArgument("control loop state: plan has the wrong number of points");
  }
  return s;
}

}  // namespace heatmpc
