// House files (core/io/house_file.h): what `heatmpc serve --house FILE` reads and what
// POST/PUT /api/v1/houses hand on after ParseJsonBody, and the forecast-sources section
// (PUT .../forecast-sources). Each is parsed and validated; a house or section accepted
// must serialise (HouseToJson, what the service stores) and read back accepted.

#include <cstddef>
#include <cstdint>

#include "core/io/house_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = heatmpc::fuzz::Text(data, size);
  heatmpc::HouseFileResult house = heatmpc::ParseHouseJson(text);
  if (house.ok()) {
    const std::string stored = heatmpc::HouseToJson(house.house);
    heatmpc::HouseFileResult again = heatmpc::ParseHouseJson(stored);
    if (!again.ok()) {
      heatmpc::fuzz::Finding("an accepted house does not read back: " +
                             again.problems.front().path + ": " + again.problems.front().message);
    }
  } else {
    for (const heatmpc::FieldProblem& p : house.problems) {
      if (p.message.empty()) heatmpc::fuzz::Finding("a problem without a message at " + p.path);
    }
  }
  heatmpc::ForecastSourcesConfig sources;
  if (heatmpc::ParseForecastSourcesJson(text, &sources).empty()) {
    heatmpc::ForecastSourcesConfig again;
    std::vector<heatmpc::FieldProblem> problems =
        heatmpc::ParseForecastSourcesJson(heatmpc::ForecastSourcesToJson(sources), &again);
    if (!problems.empty()) {
      heatmpc::fuzz::Finding("accepted forecast sources do not read back: " +
                             problems.front().path + ": " + problems.front().message);
    }
  }
  return 0;
}
