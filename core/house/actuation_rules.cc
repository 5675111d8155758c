#include "core/house/actuation_rules.h"

#include <algorithm>
#include <cmath>

namespace heatmpc {
namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

FieldProblems ValidateActuation(const HouseConfig& house, const std::string& prefix) {
  FieldProblems problems;
  auto fail = [&](const std::string& path, const std::string& message) {
    problems.push_back({prefix + path, message});
  };
  const ActuationConfig& a = house.actuation;
  const HeatPumpConfig& hp = house.heat_pump;

  if (a.valves == ValveActuation::kRoomThermostats) {
    const RoomThermostatActuationConfig& t = a.room_thermostats;
    const std::string p = "/valves";
    if (!Finite(t.deadband_k) || t.deadband_k < 0.0 || t.deadband_k > 5.0) {
      fail(p + "/deadband_k", "must be in [0, 5] K");
    }
    // The thermostat must follow the commanded state everywhere inside the comfort band:
    // open below target - deadband/2 = reference + shift - deadband/2, which must lie above
    // reference + the band's wider side (and symmetrically for closing).
    const double needed_k =
        std::max(house.comfort.band_cold_k, house.comfort.band_warm_k) + 0.5 * t.deadband_k;
    if (!Finite(t.shift_k) || t.shift_k > 20.0) {
      fail(p + "/shift_k", "must be a finite number <= 20 K");
    } else if (!(t.shift_k > needed_k)) {
      fail(p + "/shift_k", "must exceed the comfort band plus half the deadband (" +
                               std::to_string(needed_k) +
                               " K) so the thermostat follows the "
                               "commanded valve state inside the band");
    }
    if (!Finite(t.target_min_c) || t.target_min_c < 0.0 || t.target_min_c > 40.0) {
      fail(p + "/target_min_c", "must be in [0, 40] C");
    }
    if (!Finite(t.target_max_c) || t.target_max_c < 0.0 || t.target_max_c > 50.0) {
      fail(p + "/target_max_c", "must be in [0, 50] C");
    } else if (Finite(t.target_min_c) && !(t.target_min_c < t.target_max_c)) {
      fail(p + "/target_min_c", "must be below target_max_c");
    }
  }

  if (a.heat_pump != HeatPumpActuation::kSupplySetpoint) {
    const std::string p = "/heat_pump";
    const std::vector<HeatingCurvePoint>& curve = a.heating_curve;
    if (curve.size() < 2) {
      fail(p + "/curve", std::string("must hold at least two [outdoor_c, supply_c] points for ") +
                             HeatPumpActuationName(a.heat_pump));
    }
    for (size_t i = 0; i < curve.size(); ++i) {
      const std::string pi = p + "/curve/" + std::to_string(i);
      if (!Finite(curve[i].outdoor_c) || curve[i].outdoor_c < -50.0 || curve[i].outdoor_c > 50.0) {
        fail(pi + "/0", "outdoor temperature must be in [-50, 50] C");
      } else if (i > 0 && !(curve[i].outdoor_c > curve[i - 1].outdoor_c)) {
        fail(pi + "/0", "points must be sorted by strictly rising outdoor temperature");
      }
      if (!Finite(curve[i].supply_c) || curve[i].supply_c < hp.supply_temperature_min_c ||
          curve[i].supply_c > hp.supply_temperature_max_c) {
        fail(pi + "/1", "supply must lie in the heat pump's supply range [" +
                            std::to_string(hp.supply_temperature_min_c) + ", " +
                            std::to_string(hp.supply_temperature_max_c) + "] C");
      }
    }
  }
  if (a.heat_pump == HeatPumpActuation::kHeatingCurveOffset) {
    const HeatingCurveOffsetConfig& o = a.curve_offset;
    const std::string p = "/heat_pump";
    if (!Finite(o.offset_step_k) || o.offset_step_k <= 0.0 || o.offset_step_k > 10.0) {
      fail(p + "/offset_step_k", "must be in (0, 10] K");
    }
    if (!Finite(o.offset_min_k) || o.offset_min_k > 0.0 || o.offset_min_k < -30.0) {
      fail(p + "/offset_min_k", "must be in [-30, 0] K (the range must contain 0)");
    }
    if (!Finite(o.offset_max_k) || o.offset_max_k < 0.0 || o.offset_max_k > 30.0) {
      fail(p + "/offset_max_k", "must be in [0, 30] K (the range must contain 0)");
    }
  }
  if (a.heat_pump == HeatPumpActuation::kSgReady) {
    const SgReadyConfig& s = a.sg_ready;
    const std::string p = "/heat_pump";
    if (!Finite(s.state3_boost_k) || s.state3_boost_k <= 0.0 || s.state3_boost_k > 20.0) {
      fail(p + "/state3_boost_k", "must be in (0, 20] K");
    }
    if (!Finite(s.state4_boost_k) || s.state4_boost_k > 30.0) {
      fail(p + "/state4_boost_k", "must be a finite number <= 30 K");
    } else if (s.state4_allowed && Finite(s.state3_boost_k) &&
               !(s.state4_boost_k > s.state3_boost_k)) {
      fail(p + "/state4_boost_k", "must exceed state3_boost_k");
    }
  }
  const FollowingConfig& f = a.following;
  if (!Finite(f.not_following_after_s) || f.not_following_after_s < 900.0 ||
      f.not_following_after_s > 7 * 86400.0) {
    fail("/following/not_following_after_s", "must be in [900, 604800] s");
  }
  if (!Finite(f.supply_tolerance_k) || f.supply_tolerance_k <= 0.0 || f.supply_tolerance_k > 20.0) {
    fail("/following/supply_tolerance_k", "must be in (0, 20] K");
  }
  return problems;
}

}  // namespace heatmpc
