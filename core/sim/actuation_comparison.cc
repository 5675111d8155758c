#include "core/sim/actuation_comparison.h"

#include <algorithm>

#include "core/common/units.h"
#include "core/control/rule_based_controller.h"
#include "core/sim/controller_factory.h"

namespace heatmpc {

std::vector<HeatingCurvePoint> CommissionedHeatingCurve(const HouseConfig& house) {
  const RuleBasedOptions curve = RuleBasedOptions::CommissionedFor(house);
  const double reference_k = KelvinFromCelsius(house.comfort.default_reference_c);
  std::vector<HeatingCurvePoint> points;
  for (double outdoor_c : {-12.0, -5.0, 0.0, 5.0, 10.0, 15.0}) {
    const double supply_k =
        HeatingCurveSupplyK(curve, house.heat_pump, reference_k, KelvinFromCelsius(outdoor_c), 0.0);
    points.push_back({outdoor_c, CelsiusFromKelvin(supply_k)});
  }
  return points;
}

ActuationConfig CommissionedActuation(const HouseConfig& house, HeatPumpActuation heat_pump,
                                      ValveActuation valves) {
  ActuationConfig a;
  a.heat_pump = heat_pump;
  a.valves = valves;
  if (heat_pump != HeatPumpActuation::kSupplySetpoint) {
    a.heating_curve = CommissionedHeatingCurve(house);
  }
  return a;
}

std::vector<ProfileCase> StandardProfileCases(const HouseConfig& house) {
  using H = HeatPumpActuation;
  using V = ValveActuation;
  return {
      {"supply_setpoint", CommissionedActuation(house, H::kSupplySetpoint, V::kRelays)},
      {"heating_curve_offset", CommissionedActuation(house, H::kHeatingCurveOffset, V::kRelays)},
      {"sg_ready", CommissionedActuation(house, H::kSgReady, V::kRelays)},
      {"enable_relay", CommissionedActuation(house, H::kEnableRelay, V::kRelays)},
      {"room_thermostats", CommissionedActuation(house, H::kSupplySetpoint, V::kRoomThermostats)},
  };
}

StatusOr<std::vector<ProfileRun>> CompareActuationProfiles(const HouseConfig& house,
                                                           const Scenario& scenario,
                                                           const std::vector<ProfileCase>& cases,
                                                           const ClosedLoopOptions& options) {
  std::vector<ProfileRun> runs;
  for (const ProfileCase& c : cases) {
    HouseConfig with_profile = house;
    with_profile.actuation = c.actuation;
    if (FieldProblems problems = ValidateHouse(with_profile); !problems.empty()) {
      return InvalidArgument("profile " + c.name + ": " + problems.front().path + ": " +
                             problems.front().message);
    }
    StatusOr<std::unique_ptr<Controller>> controller = MakeController("mpc", with_profile);
    if (!controller.ok()) return controller.status();
    StatusOr<ClosedLoopResult> result =
        RunClosedLoop(with_profile, scenario, **controller, options);
    if (!result.ok()) return result.status();
    runs.push_back({c.name, std::move(result).value()});
  }
  return runs;
}

}  // namespace heatmpc
