#include "service/metrics.h"

#include <cstdio>

namespace heatmpc::service {
namespace {

std::string Label(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

std::string Number(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

}  // namespace

void Metrics::Histogram::Observe(double value) {
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (value <= kBuckets[i]) ++counts[i];
  }
  ++count;
  sum += value;
}

void Metrics::ObserveRequest(const std::string& method, const std::string& route, int status,
                             double latency_s) {
  MutexLock lock(mutex_);
  ++requests_[{method, route, status}];
  latency_[route].Observe(latency_s);
}

void Metrics::ObserveStep(const std::string& house_id, double step_s, bool fallback) {
  MutexLock lock(mutex_);
  for (size_t i = 0; i < kStepBuckets.size(); ++i) {
    if (step_s <= kStepBuckets[i]) ++steps_.counts[i];
  }
  ++steps_.count;
  steps_.sum += step_s;
  if (fallback) ++fallbacks_[house_id];
}

void Metrics::ObserveStepException(const std::string& house_id) {
  MutexLock lock(mutex_);
  ++exceptions_[house_id];
}

void Metrics::ObserveStepCpu(bool hourly, double cpu_s) {
  MutexLock lock(mutex_);
  step_cpu_s_[hourly ? 1 : 0] += cpu_s;
  ++step_cpu_count_[hourly ? 1 : 0];
}

void Metrics::ObserveOverload() {
  MutexLock lock(mutex_);
  ++overload_refusals_;
}

std::string Metrics::Text() const {
  MutexLock lock(mutex_);
  std::string out;
  out += "# HELP heatmpc_http_requests_total HTTP requests by method, route and status.\n";
  out += "# TYPE heatmpc_http_requests_total counter\n";
  for (const auto& [key, count] : requests_) {
    const auto& [method, route, status] = key;
    out += "heatmpc_http_requests_total{method=\"" + Label(method) + "\",route=\"" + Label(route) +
           "\",status=\"" + std::to_string(status) + "\"} " + std::to_string(count) + "\n";
  }
  out += "# HELP heatmpc_http_request_duration_seconds Request latency by route.\n";
  out += "# TYPE heatmpc_http_request_duration_seconds histogram\n";
  for (const auto& [route, h] : latency_) {
    const std::string labels = "route=\"" + Label(route) + "\"";
    for (size_t i = 0; i < kBuckets.size(); ++i) {
      out += "heatmpc_http_request_duration_seconds_bucket{" + labels + ",le=\"" +
             Number(kBuckets[i]) + "\"} " + std::to_string(h.counts[i]) + "\n";
    }
    out += "heatmpc_http_request_duration_seconds_bucket{" + labels + ",le=\"+Inf\"} " +
           std::to_string(h.count) + "\n";
    out += "heatmpc_http_request_duration_seconds_sum{" + labels + "} " + Number(h.sum) + "\n";
    out += "heatmpc_http_request_duration_seconds_count{" + labels + "} " +
           std::to_string(h.count) + "\n";
  }
  out += "# HELP heatmpc_control_step_duration_seconds Wall time of control steps (solvers).\n";
  out += "# TYPE heatmpc_control_step_duration_seconds histogram\n";
  for (size_t i = 0; i < kStepBuckets.size(); ++i) {
    out += "heatmpc_control_step_duration_seconds_bucket{le=\"" + Number(kStepBuckets[i]) + "\"} " +
           std::to_string(steps_.counts[i]) + "\n";
  }
  out += "heatmpc_control_step_duration_seconds_bucket{le=\"+Inf\"} " +
         std::to_string(steps_.count) + "\n";
  out += "heatmpc_control_step_duration_seconds_sum " + Number(steps_.sum) + "\n";
  out += "heatmpc_control_step_duration_seconds_count " + std::to_string(steps_.count) + "\n";
  out += "# HELP heatmpc_fallback_steps_total Control steps that issued a fallback setpoint.\n";
  out += "# TYPE heatmpc_fallback_steps_total counter\n";
  for (const auto& [house, count] : fallbacks_) {
    out += "heatmpc_fallback_steps_total{house=\"" + Label(house) + "\"} " + std::to_string(count) +
           "\n";
  }
  out +=
      "# HELP heatmpc_control_step_exceptions_total Control steps that raised an exception; "
      "each was answered with a fail-safe setpoint.\n";
  out += "# TYPE heatmpc_control_step_exceptions_total counter\n";
  for (const auto& [house, count] : exceptions_) {
    out += "heatmpc_control_step_exceptions_total{house=\"" + Label(house) + "\"} " +
           std::to_string(count) + "\n";
  }
  out +=
      "# HELP heatmpc_control_step_cpu_seconds CPU time of control steps on their worker "
      "thread; layer hourly: the step that also ran the flex MPC, comfort: the comfort MPC "
      "alone.\n";
  out += "# TYPE heatmpc_control_step_cpu_seconds summary\n";
  for (int hourly = 0; hourly < 2; ++hourly) {
    const std::string label = hourly ? "{layer=\"hourly\"}" : "{layer=\"comfort\"}";
    out +=
        "heatmpc_control_step_cpu_seconds_sum" + label + " " + Number(step_cpu_s_[hourly]) + "\n";
    out += "heatmpc_control_step_cpu_seconds_count" + label + " " +
           std::to_string(step_cpu_count_[hourly]) + "\n";
  }
  out +=
      "# HELP heatmpc_overload_refusals_total Writes refused with 503 overloaded because too "
      "many control steps waited for a worker.\n";
  out += "# TYPE heatmpc_overload_refusals_total counter\n";
  out += "heatmpc_overload_refusals_total " + std::to_string(overload_refusals_) + "\n";
  return out;
}

}  // namespace heatmpc::service
