#pragma once
// Reading house files (houses/*.json) into HouseConfig.
//
// A house file is JSON. Every field is named with its unit (see houses/bk2020.json and
// docs/house-file.md). Keys starting with "_" are comments and ignored; any other unknown
// key is an error, so a typo is never silently dropped. Optional sections and fields take
// the defaults of HouseConfig. Loading reports every problem found, each with the JSON
// pointer of the field to blame, and never returns a half-loaded house.

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/house/house.h"

namespace heatmpc {

struct HouseFileResult {
  HouseConfig house;       // valid only when problems is empty
  FieldProblems problems;  // syntax, type and validation problems
  bool ok() const { return problems.empty(); }
};

// Parses and validates house JSON text.
HouseFileResult ParseHouseJson(const std::string& text);

// Reads a file and parses it; a read error is reported at path "".
HouseFileResult LoadHouseFile(const std::string& path);

// The "forecast_sources" section alone (the body of PUT .../forecast-sources): parsed and
// validated with the house file's rules, problems with pointers relative to the body.
// *config is changed only when there is no problem.
FieldProblems ParseForecastSourcesJson(const std::string& text, ForecastSourcesConfig* config);
std::string ForecastSourcesToJson(const ForecastSourcesConfig& config);

// Serialises a house back to house-file JSON (round-trips through ParseHouseJson).
std::string HouseToJson(const HouseConfig& house, int indent = 2);

}  // namespace heatmpc
