#pragma once
// Unit conversions and physical constants. Internally everything is SI and kelvin; people
// and clients see degrees Celsius, watts, kWh and DKK (docs/api.md). Names carry units.

#include <cmath>

namespace heatmpc {

inline constexpr double kZeroCelsiusInKelvin = 273.15;
inline constexpr double kSecondsPerHour = 3600.0;
inline constexpr double kWattHoursPerKilowattHour = 1000.0;

constexpr double KelvinFromCelsius(double temperature_c) {
  return temperature_c + kZeroCelsiusInKelvin;
}
constexpr double CelsiusFromKelvin(double temperature_k) {
  return temperature_k - kZeroCelsiusInKelvin;
}
// Celsius for people and clients: the kelvin round trip of a posted 20.4 C gives
// 20.399999999999977; rounded to a micro-kelvin (far below any sensor's resolution) it
// reads back as sent.
inline double CelsiusForOutput(double temperature_k) {
  return std::round(CelsiusFromKelvin(temperature_k) * 1e6) / 1e6;
}
// Energy of a constant power held for a duration.
constexpr double KilowattHoursFromWattSeconds(double energy_ws) {
  return energy_ws / kSecondsPerHour / kWattHoursPerKilowattHour;
}

}  // namespace heatmpc
