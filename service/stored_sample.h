#pragma once
// How a sample is kept in the store (db::MeasurementRecord::body), apart from the REST
// format: a REST field renamed or a unit changed for clients must not change what a house's
// history reads back as. Written as JSON with a version:
//
//   {"stored_sample": 1, "time_s": 1610000000,
//    "rooms": {"0.1": {"temperature_k": 294.15, "valve_open": true}, ...},
//    "outdoor_temperature_k": 272.1, "solar_irradiance_w_m2": 120, "supply_temperature_k": 303.2,
//    "return_temperature_k": 299.0, "heat_pump_electric_power_w": 950, "pv_power_w": 0}
//
// in kelvin and watts as the core holds them (every double written to round-trip exactly,
// not rounded for people as REST's Celsius is), absent values left out, rooms by id.
// Samples stored before this format (0.1-0.2: the REST body as posted) still decode,
// through the REST parser as they were written.
//
// A stored sample was checked against the house of its time: after a PUT of the house
// removed or renamed a room, its entries name no room of this house and are left out (the
// rest of the sample stands), else the house could not open again.

#include <string>

#include "core/common/status.h"
#include "core/house/house.h"
#include "core/signals/signals.h"
#include "service/wire_input.h"

namespace heatmpc::service {

std::string EncodeStoredSample(const Measurement& m, const HouseConfig& house);

// Errors: kInvalidArgument naming what does not parse (a value not a finite number, a valve
// not a boolean, neither format). ranges apply to samples of the REST format only (the new
// format holds only what was checked when it arrived).
StatusOr<Measurement> DecodeStoredSample(const std::string& body, const HouseConfig& house,
                                         const InputRanges& ranges);

}  // namespace heatmpc::service
