// Every JSON body parser of the REST API and the MQTT commands (service/wire_input.h,
// service/wire_schedule.h) on one input, against the default house: the body is parsed as
// the handlers parse it (ParseJsonBody) and then read as measurements, references,
// forecasts of each kind, a step request, a schedule and an away override. Every refusal
// is rendered as the API's error body, as a handler would answer it.

#include <cstddef>
#include <cstdint>

#include "api/http_types.h"
#include "service/wire_input.h"
#include "service/wire_schedule.h"
#include "tests/fuzz/fuzz_support.h"
#include "tests/support/test_house.h"

namespace {

using heatmpc::Status;
namespace service = heatmpc::service;

void Answer(const Status& status) {
  if (status.ok()) return;
  const heatmpc::api::Response response = heatmpc::api::StatusResponse(status);
  if (response.status < 400 || response.status >= 500) {
    heatmpc::fuzz::Finding("a refused body answered HTTP " + std::to_string(response.status) +
                           ": " + status.message());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const heatmpc::HouseConfig& house = heatmpc::testing::DefaultHouse();
  const service::InputRanges ranges;
  heatmpc::StatusOr<nlohmann::json> body = service::ParseJsonBody(heatmpc::fuzz::Text(data, size));
  if (!body.ok()) {
    Answer(body.status());
    return 0;
  }
  std::vector<heatmpc::Measurement> samples;
  std::vector<std::string> pointers, ignored;
  Status s = service::ParseMeasurements(*body, house, ranges, 100, &samples, &pointers, &ignored);
  Answer(s);
  if (s.ok() && (samples.empty() || samples.size() != pointers.size())) {
    heatmpc::fuzz::Finding("accepted measurements without one pointer per sample");
  }
  std::vector<std::pair<int, double>> references;
  Answer(service::ParseReferences(*body, house, &references));
  for (auto kind : {service::ForecastKind::kWeather, service::ForecastKind::kPrices,
                    service::ForecastKind::kPv}) {
    service::ParsedForecast forecast;
    Answer(service::ParseForecast(*body, kind, ranges, 100, &forecast));
  }
  heatmpc::StatusOr<int64_t> step = service::ParseStepRequest(*body);
  if (!step.ok()) Answer(step.status());
  heatmpc::ReferenceSchedule schedule;
  if (Status st = service::ParseSchedule(*body, house, &schedule); st.ok()) {
    // What is stored is given back as ScheduleJson and must read back the same.
    heatmpc::ReferenceSchedule again;
    if (!service::ParseSchedule(service::ScheduleJson(schedule, house), house, &again).ok()) {
      heatmpc::fuzz::Finding("an accepted schedule does not read back");
    }
  } else {
    Answer(st);
  }
  heatmpc::AwayOverride away;
  if (Status st = service::ParseAway(*body, house, &away); st.ok()) {
    (void)service::AwayJson(away, house).dump();
  } else {
    Answer(st);
  }
  return 0;
}
