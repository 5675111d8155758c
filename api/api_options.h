#pragma once
// The HTTP side of the server's settings (the service's policy is
// service/service_options.h). Defaults, units and trade-offs beside each field.

#include <cstddef>
#include <memory>
#include <string>

#include "core/common/problems.h"
#include "core/house/house.h"

namespace heatmpc::service {
class Automation;  // service/automation.h
}  // namespace heatmpc::service

namespace heatmpc::api {

struct ApiOptions {
  // Largest request body accepted, bytes; larger is 413. 1 MiB holds about 3000 samples.
  size_t max_body_bytes = 1 << 20;
  // Bearer token required for writes (POST, PUT, DELETE). Empty refuses every write.
  std::string write_token;
  // Bearer token required for reads when non-empty (the write token is accepted too).
  std::string read_token;
  // Folder of the dashboard (index.html and files served under /static/); may not exist.
  std::string web_static_dir;
  // The dashboard's chart library (uPlot's dist folder), served under /vendor/uplot/; may
  // not exist (the page then says its charts cannot draw).
  std::string vendor_uplot_dir;

  // What the MQTT bridge and the forecast fetchers share with the API (forecast-source
  // settings, their reports for health and metrics); null: the router makes its own.
  std::shared_ptr<service::Automation> automation;
  // The house a sketched new house (POST /api/v1/houses with "sketch") takes its parameters
  // from, scaled by floor area (core/house/house_sketch.h); null: sketches are refused.
  std::shared_ptr<const HouseConfig> sketch_reference;
  // Every problem, each naming its field (the option's name) and the rule; empty: valid.
  FieldProblems Validate() const {
    FieldProblems problems;
    if (max_body_bytes < 1024) problems.push_back({"max_body_bytes", "must be at least 1024"});
    return problems;
  }
};

}  // namespace heatmpc::api
