#include "service/model_report.h"

#include <cmath>
#include <cstdio>

#include "core/common/time.h"

namespace heatmpc::service {
namespace {

nlohmann::json RmsJson(const std::vector<double>& horizons, const std::vector<double>& rms) {
  nlohmann::json j = nlohmann::json::object();
  for (size_t h = 0; h < horizons.size(); ++h) {
    char key[32];
    std::snprintf(key, sizeof(key), "%gh", horizons[h]);
    j[key] = std::isfinite(rms[h]) ? nlohmann::json(rms[h]) : nlohmann::json();
  }
  return j;
}

// A temperature in kelvin as degrees Celsius to 0.01 K (what a chart can show; keeps the
// report small), null when missing.
nlohmann::json CelsiusOrNull(double kelvin) {
  if (!std::isfinite(kelvin)) return nullptr;
  return std::round((kelvin - 273.15) * 100.0) / 100.0;
}

// IdentificationResult::holdout_series: the times once (start and step), per room three
// arrays of the holdout's length.
nlohmann::json HoldoutSeriesJson(const IdentificationResult& r) {
  nlohmann::json rooms = nlohmann::json::array();
  for (const IdentificationResult::RoomHoldoutSeries& room : r.holdout_series) {
    auto values = [](const std::vector<double>& k) {
      nlohmann::json a = nlohmann::json::array();
      for (double v : k) a.push_back(CelsiusOrNull(v));
      return a;
    };
    rooms.push_back({{"room", room.room_id},
                     {"measured_c", values(room.measured_k)},
                     {"old_c", values(room.old_k)},
                     {"new_c", values(room.new_k)}});
  }
  return {{"start", FormatTime(r.holdout_start_s)},
          {"step_s", r.holdout_sample_time_s},
          {"origin_every_s", r.holdout_origin_every_s},
          {"rooms", rooms}};
}

}  // namespace

nlohmann::json IdentificationReportJson(const IdentificationResult& r,
                                        const std::vector<std::vector<double>>* physical) {
  nlohmann::json j;
  j["accepted"] = r.accepted;
  j["reason"] = r.reason;
  j["source"] = r.source;
  j["first_time"] = FormatTime(r.first_time_s);
  j["holdout_start"] = FormatTime(r.holdout_start_s);
  j["end_time"] = FormatTime(r.end_time_s);
  j["fit_samples"] = r.fit_samples;
  j["holdout_samples"] = r.holdout_samples;
  j["horizons_h"] = r.horizons_h;
  j["old_total_rms_k"] = r.old_total_rms_k;
  j["new_total_rms_k"] = r.new_total_rms_k;
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  j["heat"] = {{"samples", r.heat_samples},
               {"rms_old_w", number(r.heat_rms_old_w)},
               {"rms_new_w", number(r.heat_rms_new_w)}};
  j["fit"] = {{"iterations", r.fit.iterations},
              {"simulations", r.fit.simulations},
              {"initial_cost", r.fit.initial_cost},
              {"final_cost", r.fit.final_cost},
              {"fit_rms_old_k", r.fit.fit_rms_old_k},
              {"fit_rms_new_k", r.fit.fit_rms_new_k},
              {"wall_s", r.fit.wall_s},
              {"converged", r.fit.converged},
              {"budget_reached", r.fit.budget_reached}};
  nlohmann::json rooms = nlohmann::json::array();
  double physical_total = 0.0;
  int physical_rooms = 0;
  for (size_t i = 0; i < r.rooms.size(); ++i) {
    const RoomPredictionRms& room = r.rooms[i];
    nlohmann::json jr = {{"room", room.room_id},
                         {"old_rms_k", RmsJson(r.horizons_h, room.old_rms_k)},
                         {"new_rms_k", RmsJson(r.horizons_h, room.new_rms_k)},
                         {"predictions", room.predictions}};
    if (physical) {
      jr["physical_rms_k"] = RmsJson(r.horizons_h, (*physical)[i]);
      if (std::isfinite((*physical)[i].back())) {
        physical_total += (*physical)[i].back();
        ++physical_rooms;
      }
    }
    rooms.push_back(jr);
  }
  j["rooms"] = rooms;
  // Absent from reports without it (a stand-in identification, older versions).
  if (!r.holdout_series.empty()) j["holdout_series"] = HoldoutSeriesJson(r);
  if (physical && physical_rooms > 0) j["physical_total_rms_k"] = physical_total / physical_rooms;
  nlohmann::json params = nlohmann::json::array();
  for (const IdentifiedParameter& p : r.parameters) {
    params.push_back({{"path", p.path},
                      {"old", p.old_value},
                      {"new", p.new_value},
                      {"std_error", std::isfinite(p.std_error) ? nlohmann::json(p.std_error)
                                                               : nlohmann::json()}});
  }
  j["parameters"] = params;
  j["held_parameters"] = r.held_parameters;
  // The single-zone fit (thesis section 4.2): its own verdict; the version carries its
  // values only when both it and the multi-zone fit are accepted (docs/identification.md).
  const SingleZoneIdentification& sz = r.single_zone;
  nlohmann::json sz_params = nlohmann::json::array();
  for (const IdentifiedParameter& p : sz.parameters) {
    sz_params.push_back({{"path", p.path},
                         {"old", p.old_value},
                         {"new", p.new_value},
                         {"std_error", number(p.std_error)}});
  }
  j["single_zone"] = {
      {"fitted", sz.fitted},
      {"accepted", sz.accepted},
      {"reason", sz.reason},
      {"fit_samples", sz.fit_samples},
      {"measured_heat_samples", sz.measured_heat_samples},
      {"old_rms_k", sz.fitted ? RmsJson(r.horizons_h, sz.old_rms_k) : nlohmann::json::object()},
      {"new_rms_k", sz.fitted ? RmsJson(r.horizons_h, sz.new_rms_k) : nlohmann::json::object()},
      {"predictions", sz.predictions},
      {"parameters", sz_params},
      {"fit",
       {{"iterations", sz.fit.iterations},
        {"simulations", sz.fit.simulations},
        {"fit_rms_old_k", sz.fit.fit_rms_old_k},
        {"fit_rms_new_k", sz.fit.fit_rms_new_k},
        {"wall_s", sz.fit.wall_s},
        {"converged", sz.fit.converged}}}};
  return j;
}

}  // namespace heatmpc::service
