#pragma once
// Prometheus metrics (text exposition format 0.0.4): request counts and latencies per
// route, control-step times, fallbacks, and per-house gauges added at scrape time.
//
// Thread-safety: every method may be called from any thread (one short mutex).

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>

#include "service/thread_annotations.h"

namespace heatmpc::service {

class Metrics {
 public:
  void ObserveRequest(const std::string& method, const std::string& route, int status,
                      double latency_s);
  void ObserveStep(const std::string& house_id, double step_s, bool fallback);
  // A control step that raised an exception (caught at the step boundary).
  void ObserveStepException(const std::string& house_id);
  // CPU time of one control step on its worker thread; hourly: the step that also ran the
  // flex MPC (the hourly layer), else the comfort MPC alone.
  void ObserveStepCpu(bool hourly, double cpu_s);
  // A write refused because too many control steps waited (503 overloaded).
  void ObserveOverload();
  // Exposition text of the counters and histograms (the caller appends gauges).
  std::string Text() const;

 private:
  static constexpr std::array<double, 12> kBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                      0.05,   0.1,   0.25,   0.5,   1.0,  5.0};
  struct Histogram {
    std::array<uint64_t, kBuckets.size()> counts{};
    uint64_t count = 0;
    double sum = 0.0;
    void Observe(double value);
  };
  static constexpr std::array<double, 8> kStepBuckets = {0.01, 0.05, 0.1,  0.5,
                                                         1.0,  2.5,  10.0, 60.0};
  struct StepHistogram {
    std::array<uint64_t, kStepBuckets.size()> counts{};
    uint64_t count = 0;
    double sum = 0.0;
  };
  mutable Mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, uint64_t> requests_ GUARDED_BY(mutex_);
  std::map<std::string, Histogram> latency_;  // by route
  StepHistogram steps_;
  std::map<std::string, uint64_t> fallbacks_;   // by house
  std::map<std::string, uint64_t> exceptions_;  // by house
  std::array<double, 2> step_cpu_s_{};          // [0] comfort only, [1] hourly (flex too)
  std::array<uint64_t, 2> step_cpu_count_{};
  uint64_t overload_refusals_ = 0;
};

}  // namespace heatmpc::service
