#include "api/house_runtime.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "api/json_output.h"
#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc::api {
namespace {

constexpr int64_t kForecastKeepBehindS = 2 * 86400;  // prices use "a day earlier"
constexpr int64_t kForecastWindowAheadS = 3 * 86400;

template <typename Point>
void ReplaceFrom(std::vector<Point>* points, const std::vector<Point>& incoming) {
  if (incoming.empty()) return;
  const int64_t first_s = incoming.front().time_s;
  points->erase(std::remove_if(points->begin(), points->end(),
                               [&](const Point& p) { return p.time_s >= first_s; }),
                points->end());
  points->insert(points->end(), incoming.begin(), incoming.end());
}

template <typename Point>
std::vector<Point> Window(const std::vector<Point>& points, int64_t from_s, int64_t to_s) {
  std::vector<Point> out;
  for (const Point& p : points) {
    if (p.time_s >= from_s && p.time_s < to_s) out.push_back(p);
  }
  return out;
}

template <typename Point>
void DropBefore(std::vector<Point>* points, int64_t before_s) {
  points->erase(std::remove_if(points->begin(), points->end(),
                               [&](const Point& p) { return p.time_s < before_s; }),
                points->end());
}

double WeightedMean(const HouseConfig& house, const std::vector<RoomEstimate>& estimates,
                    bool floor) {
  double weighted = 0.0, area = 0.0;
  for (size_t i = 0; i < house.rooms.size() && i < estimates.size(); ++i) {
    const double a = house.rooms[i].floor_area_m2;
    weighted += a * (floor ? estimates[i].floor_temperature_k : estimates[i].temperature_k);
    area += a;
  }
  return area > 0.0 ? weighted / area : 0.0;
}

ApiError StorageError(const Status& s) {
  return ApiError{500, "storage_error", "could not store: " + s.message(), ""};
}

}  // namespace

double MeanRoomTemperatureK(const HouseConfig& house, const std::vector<RoomEstimate>& estimates) {
  return WeightedMean(house, estimates, false);
}
double MeanFloorTemperatureK(const HouseConfig& house, const std::vector<RoomEstimate>& estimates) {
  return WeightedMean(house, estimates, true);
}

HouseRuntime::HouseRuntime(const HouseConfig& house, std::unique_ptr<ControlEngine> engine,
                           db::Store* store, const ServiceOptions* options, Metrics* metrics,
                           WorkerPool* pool)
    : house_(house),
      engine_(std::move(engine)),
      store_(store),
      options_(options),
      metrics_(metrics),
      pool_(pool) {}

StatusOr<std::unique_ptr<HouseRuntime>> HouseRuntime::Open(const HouseConfig& house,
                                                           std::unique_ptr<ControlEngine> engine,
                                                           db::Store* store,
                                                           const ServiceOptions* options,
                                                           Metrics* metrics, WorkerPool* pool) {
  std::unique_ptr<HouseRuntime> runtime(
      new HouseRuntime(house, std::move(engine), store, options, metrics, pool));
  if (Status s = runtime->Restore(); !s.ok()) return s;
  return runtime;
}

Status HouseRuntime::Restore() {
  std::lock_guard<std::mutex> lock(write_mutex_);
  references_c_.assign(house_.rooms.size(), house_.comfort.default_reference_c);
  auto references = store_->References(house_.id);
  if (!references.ok()) return references.status();
  for (const auto& [room, value] : *references) {
    if (int i = house_.RoomIndex(room); i >= 0) references_c_[i] = value;
  }
  auto stored = store_->LatestLoopState(house_.id);
  if (!stored.ok()) return stored.status();
  if (*stored) {
    auto decoded = engine_->Decode((*stored)->state);
    if (!decoded.ok()) {
      return Internal("house '" + house_.id +
                      "': stored loop state does not decode: " + decoded.status().message());
    }
    state_ = std::move(decoded).value();
    fresh_ = false;
    setpoints_computed_at_s_ = (*stored)->saved_at_s;
    last_step_wall_s_ = (*stored)->saved_at_s;
  } else {
    state_ = engine_->InitialState(engine_->SlotStart(options_->now_s()));
  }
  auto latest = store_->LatestMeasurement(house_.id);
  if (!latest.ok()) return latest.status();
  if (*latest) {
    nlohmann::json body;
    ApiError error;
    std::vector<Measurement> samples;
    std::vector<std::string> pointers;
    if (!ParseJsonBody((*latest)->body, &body, &error) ||
        !ParseMeasurements(body, house_, options_->ranges, 1, &samples, &pointers, &error)) {
      return Internal("house '" + house_.id + "': stored sample does not parse: " + error.message);
    }
    latest_measurement_ = samples.front();
    has_measurement_ = true;
  }
  const int64_t anchor_s = has_measurement_ ? latest_measurement_.time_s : state_.last_step_s;
  const int64_t from_s = anchor_s - kForecastKeepBehindS;
  const int64_t to_s = INT64_MAX;
  for (ForecastKind kind : {ForecastKind::kWeather, ForecastKind::kPrices, ForecastKind::kPv}) {
    auto points = store_->Forecast(house_.id, ForecastKindName(kind), from_s, to_s);
    if (!points.ok()) return points.status();
    for (const db::ForecastPointRecord& p : *points) {
      if (kind == ForecastKind::kWeather)
        forecasts_.weather.push_back({p.time_s, p.value_a, p.value_b});
      if (kind == ForecastKind::kPrices) forecasts_.prices.push_back({p.time_s, p.value_a});
      if (kind == ForecastKind::kPv) forecasts_.pv.push_back({p.time_s, p.value_a});
    }
    auto issued = store_->ForecastIssuedAt(house_.id, ForecastKindName(kind));
    if (!issued.ok()) return issued.status();
    forecasts_.issued_at_s = std::max(forecasts_.issued_at_s, *issued);
  }
  estimates_ = engine_->Estimates(state_);
  PublishLocked();
  // A sample acknowledged just before a crash may have opened a slot whose step never
  // committed: run it now so the house gets the setpoints it is owed.
  if (has_measurement_ &&
      (fresh_ || engine_->SlotStart(latest_measurement_.time_s) > state_.last_step_s)) {
    ApiError error;
    if (!StepLocked(latest_measurement_.time_s, latest_measurement_, &error)) {
      return Internal("house '" + house_.id + "': catch-up step failed: " + error.message);
    }
  }
  return Status::Ok();
}

std::shared_ptr<const HouseSnapshot> HouseRuntime::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

void HouseRuntime::PublishLocked() {
  auto s = std::make_shared<HouseSnapshot>();
  s->setpoints = state_.last_setpoints;
  if (s->setpoints.valves_open.size() != house_.rooms.size()) {
    s->setpoints.valves_open.resize(house_.rooms.size(), false);
  }
  s->setpoints_computed_at_s = fresh_ ? 0 : setpoints_computed_at_s_;
  s->notes = notes_;
  s->plan = state_.plan;
  s->estimates = estimates_;
  s->estimate_time_s = state_.ekf.time_s;
  s->references_c = references_c_;
  s->last_step_s = fresh_ ? 0 : state_.last_step_s;
  s->last_step_wall_s = last_step_wall_s_;
  s->last_measurement_s = has_measurement_ ? latest_measurement_.time_s : 0;
  s->steps_run = steps_run_;
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_ = std::move(s);
}

std::vector<std::string> HouseRuntime::MeasurementSeries() const {
  std::vector<std::string> names = {"outdoor_temperature_c",      "solar_irradiance_w_m2",
                                    "supply_temperature_c",       "return_temperature_c",
                                    "heat_pump_electric_power_w", "pv_power_w",
                                    "delivered_heat_power_w",     "grid_power_w"};
  for (const RoomConfig& room : house_.rooms) {
    names.push_back("room_temperature_c." + room.id);
    names.push_back("valve_open." + room.id);
  }
  return names;
}

std::vector<std::string> HouseRuntime::SeriesNames() const {
  std::vector<std::string> names = MeasurementSeries();
  for (const char* name :
       {"setpoint_supply_temperature_c", "setpoint_heat_pump_on", "setpoint_open_valves",
        "setpoint_fallback", "setpoint_stale", "solve_time_ms", "estimated_mean_room_temperature_c",
        "estimated_mean_floor_temperature_c", "planned_heat_power_w", "planned_heat_pump_on",
        "forecast.outdoor_temperature_c", "forecast.solar_irradiance_w_m2",
        "forecast.price_dkk_per_kwh", "forecast.pv_power_w"}) {
    names.push_back(name);
  }
  for (const RoomConfig& room : house_.rooms) {
    for (const char* prefix : {"setpoint_valve_open.", "estimated_room_temperature_c.",
                               "estimated_floor_temperature_c.", "reference_c."}) {
      names.push_back(prefix + room.id);
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<db::SeriesValue> HouseRuntime::MeasurementValues(const Measurement& m) const {
  std::vector<db::SeriesValue> v;
  auto add = [&](const char* name, const std::optional<double>& value, bool kelvin) {
    if (value) v.push_back({name, kelvin ? CelsiusFromKelvin(*value) : *value});
  };
  add("outdoor_temperature_c", m.outdoor_temperature_k, true);
  add("solar_irradiance_w_m2", m.solar_irradiance_w_m2, false);
  add("supply_temperature_c", m.supply_temperature_k, true);
  add("return_temperature_c", m.return_temperature_k, true);
  add("heat_pump_electric_power_w", m.heat_pump_electric_power_w, false);
  add("pv_power_w", m.pv_power_w, false);
  // Derived from the same sample, so the dashboard can compare delivered heat with the
  // plan and show what was bought: heat = c q_tot (T_supply - T_return) over the circuits
  // reported open (eq. 7.3); grid = max(P_e - P_pv, 0), PV taken as 0 when not reported.
  if (m.supply_temperature_k && m.return_temperature_k && !m.valves_open.empty()) {
    double flow_kg_per_s = 0.0;
    for (size_t i = 0; i < house_.rooms.size() && i < m.valves_open.size(); ++i) {
      if (m.valves_open[i].value_or(false)) flow_kg_per_s += house_.rooms[i].nominal_flow_kg_per_s;
    }
    add("delivered_heat_power_w",
        std::max(0.0, house_.water_specific_heat_j_per_kg_k * flow_kg_per_s *
                          (*m.supply_temperature_k - *m.return_temperature_k)),
        false);
  }
  if (m.heat_pump_electric_power_w) {
    add("grid_power_w", std::max(0.0, *m.heat_pump_electric_power_w - m.pv_power_w.value_or(0.0)),
        false);
  }
  for (size_t i = 0; i < house_.rooms.size(); ++i) {
    if (i < m.room_temperature_k.size() && m.room_temperature_k[i]) {
      v.push_back({"room_temperature_c." + house_.rooms[i].id,
                   CelsiusFromKelvin(*m.room_temperature_k[i])});
    }
    if (i < m.valves_open.size() && m.valves_open[i]) {
      v.push_back({"valve_open." + house_.rooms[i].id, *m.valves_open[i] ? 1.0 : 0.0});
    }
  }
  return v;
}

bool HouseRuntime::CheckTimeLocked(int64_t time_s, const std::string& field,
                                   ApiError* error) const {
  const int64_t now_s = options_->now_s();
  if (time_s > now_s + options_->max_future_s) {
    *error =
        ApiError{422, "time_in_future",
                 FormatTime(time_s) + " is more than " + std::to_string(options_->max_future_s) +
                     " s after the server's clock (" + FormatTime(now_s) + ")",
                 field};
    return false;
  }
  if (!fresh_ && time_s < state_.last_step_s - options_->max_backfill_s) {
    *error = ApiError{
        422, "before_horizon",
        FormatTime(time_s) + " is more than " + std::to_string(options_->max_backfill_s) +
            " s before the house's last control step (" + FormatTime(state_.last_step_s) + ")",
        field};
    return false;
  }
  return true;
}

bool HouseRuntime::AddMeasurements(std::vector<Measurement> samples,
                                   const std::vector<std::string>& pointers, int* steps_run,
                                   ApiError* error) {
  *steps_run = 0;
  std::lock_guard<std::mutex> lock(write_mutex_);
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!CheckTimeLocked(samples[i].time_s, pointers[i] + "/time", error)) return false;
  }
  // Same time twice in one request: the later one wins, as if posted one after the other.
  std::vector<size_t> order(samples.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return samples[a].time_s < samples[b].time_s; });
  std::vector<Measurement> sorted;
  for (size_t i : order) {
    if (!sorted.empty() && sorted.back().time_s == samples[i].time_s) {
      sorted.back() = std::move(samples[i]);
    } else {
      sorted.push_back(std::move(samples[i]));
    }
  }
  std::vector<db::MeasurementRecord> records;
  for (const Measurement& m : sorted) {
    records.push_back({m.time_s, MeasurementToJson(m, house_).dump(), MeasurementValues(m)});
  }
  if (Status s =
          store_->AddMeasurements(house_.id, records, MeasurementSeries(), options_->now_s());
      !s.ok()) {
    *error = StorageError(s);
    return false;
  }
  // Stored and durable from here on; the steps below only add to it.
  for (const Measurement& m : sorted) {
    if (!has_measurement_ || m.time_s >= latest_measurement_.time_s) {
      latest_measurement_ = m;
      has_measurement_ = true;
    }
    const int64_t slot_s = engine_->SlotStart(m.time_s);
    if (fresh_ || slot_s > state_.last_step_s) {
      if (!StepLocked(m.time_s, m, error)) {
        PublishLocked();
        return false;
      }
      ++*steps_run;
    }
  }
  PublishLocked();
  return true;
}

ControlStepInputs HouseRuntime::InputsLocked(int64_t time_s, const Measurement& measurement) const {
  ControlStepInputs in;
  in.time_s = time_s;
  in.measurement = measurement;
  const int64_t slot_s = engine_->SlotStart(time_s);
  in.forecasts.issued_at_s = forecasts_.issued_at_s;
  in.forecasts.weather = Window(forecasts_.weather, slot_s - 3600, slot_s + kForecastWindowAheadS);
  in.forecasts.prices =
      Window(forecasts_.prices, slot_s - kForecastKeepBehindS, slot_s + kForecastWindowAheadS);
  in.forecasts.pv = Window(forecasts_.pv, slot_s - 3600, slot_s + kForecastWindowAheadS);
  for (double c : references_c_) in.references_k.push_back(KelvinFromCelsius(c));
  return in;
}

void HouseRuntime::TrimForecastsLocked(int64_t before_s) {
  DropBefore(&forecasts_.weather, before_s);
  DropBefore(&forecasts_.prices, before_s);
  DropBefore(&forecasts_.pv, before_s);
}

bool HouseRuntime::StepLocked(int64_t time_s, const Measurement& measurement, ApiError* error) {
  const int64_t slot_s = engine_->SlotStart(time_s);
  if (!fresh_ && slot_s <= state_.last_step_s) {
    *error = ApiError{
        409, "slot_already_stepped",
        "the slot starting " + FormatTime(slot_s) + " is at or before the last control step (" +
            FormatTime(state_.last_step_s) + "); issued setpoints are never rewritten",
        ""};
    return false;
  }
  ControlLoopState next = fresh_ ? engine_->InitialState(slot_s) : state_;
  const ControlStepInputs inputs = InputsLocked(time_s, measurement);
  std::optional<StatusOr<ControlStepResult>> result;
  double step_s = 0.0;
  std::string exception;  // what the engine threw, if it did
  pool_->Run([&] {
    const auto start = std::chrono::steady_clock::now();
    // The barrier: a defect in one house's step (a solver, the loop) must not end the
    // process and every other house with it. The house gets the fail-safe setpoint.
    try {
      result.emplace(engine_->Step(inputs, &next));
    } catch (const std::exception& e) {
      exception = e.what();
    } catch (...) {
      exception = "unknown exception";
    }
    if (!exception.empty()) {
      next = fresh_ ? engine_->InitialState(slot_s) : state_;
      try {
        result.emplace(engine_->FailSafeStep(inputs, &next, "internal error: " + exception));
      } catch (const std::exception& e) {
        result.emplace(Internal("the fail-safe step failed too: " + std::string(e.what())));
      } catch (...) {
        result.emplace(Internal("the fail-safe step failed too"));
      }
    }
    step_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  });
  if (!exception.empty()) {
    metrics_->ObserveStepException(house_.id);
    if (options_->log_error) {
      options_->log_error(
          "house '" + house_.id + "': the control step for " + FormatTime(slot_s) +
          " raised an exception (" + exception + "); " +
          (result->ok() ? "fail-safe setpoint issued" : result->status().message()));
    }
  }
  if (!result->ok()) {
    const Status& s = result->status();
    if (s.code() == StatusCode::kFailedPrecondition) {
      *error = ApiError{409, "slot_already_stepped", s.message(), ""};
    } else {
      *error = ApiError{500, "control_step_failed", s.message(), ""};
    }
    return false;
  }
  const ControlStepResult& r = result->value();
  const int64_t now_s = options_->now_s();
  db::StepRecord record;
  record.time_s = slot_s;
  record.computed_at_s = now_s;
  record.setpoints = r.setpoints;
  record.loop_state = engine_->Encode(next);
  if (r.hourly_ran && r.plan) {
    record.plan = BudgetJson(r.plan).dump();
    record.plan_computed_at_s = r.plan->computed_at_s;
  }
  const Setpoints& sp = r.setpoints;
  const bool fallback = sp.source == SetpointSource::kFallback;
  auto& v = record.values;
  v.push_back({"setpoint_supply_temperature_c", CelsiusFromKelvin(sp.supply_temperature_k)});
  v.push_back({"setpoint_heat_pump_on", sp.heat_pump_on ? 1.0 : 0.0});
  v.push_back({"setpoint_fallback", fallback ? 1.0 : 0.0});
  v.push_back({"setpoint_stale", sp.stale ? 1.0 : 0.0});
  v.push_back({"solve_time_ms", sp.solve_time_ms});
  int open = 0;
  for (size_t i = 0; i < house_.rooms.size(); ++i) {
    const bool is_open = i < sp.valves_open.size() && sp.valves_open[i];
    open += is_open;
    v.push_back({"setpoint_valve_open." + house_.rooms[i].id, is_open ? 1.0 : 0.0});
    v.push_back({"reference_c." + house_.rooms[i].id, references_c_[i]});
    if (i < r.estimates.size()) {
      v.push_back({"estimated_room_temperature_c." + house_.rooms[i].id,
                   CelsiusFromKelvin(r.estimates[i].temperature_k)});
      v.push_back({"estimated_floor_temperature_c." + house_.rooms[i].id,
                   CelsiusFromKelvin(r.estimates[i].floor_temperature_k)});
    }
  }
  v.push_back({"setpoint_open_valves", static_cast<double>(open)});
  v.push_back({"estimated_mean_room_temperature_c",
               CelsiusFromKelvin(MeanRoomTemperatureK(house_, r.estimates))});
  v.push_back({"estimated_mean_floor_temperature_c",
               CelsiusFromKelvin(MeanFloorTemperatureK(house_, r.estimates))});
  if (next.plan) {
    for (const BudgetPoint& p : next.plan->points) {
      if (p.time_s <= slot_s && slot_s < p.time_s + static_cast<int64_t>(next.plan->time_step_s)) {
        v.push_back({"planned_heat_power_w", p.heat_power_w});
        v.push_back({"planned_heat_pump_on", p.heat_pump_on ? 1.0 : 0.0});
      }
    }
  }
  if (fallback) record.events.push_back({slot_s, "fallback", sp.reason});
  if (sp.stale) record.events.push_back({slot_s, "stale", sp.reason});
  for (const std::string& note : r.notes) record.events.push_back({slot_s, "note", note});
  if (Status s = store_->SaveStep(house_.id, record); !s.ok()) {
    *error = StorageError(s);
    return false;
  }
  state_ = std::move(next);
  fresh_ = false;
  notes_ = r.notes;
  estimates_ = r.estimates;
  setpoints_computed_at_s_ = now_s;
  last_step_wall_s_ = now_s;
  ++steps_run_;
  TrimForecastsLocked(slot_s - kForecastKeepBehindS);
  metrics_->ObserveStep(house_.id, step_s, fallback);
  return true;
}

bool HouseRuntime::SetReferences(const std::vector<std::pair<int, double>>& references,
                                 ApiError* error) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  std::vector<db::ReferenceRecord> changes;
  for (const auto& [index, value] : references) changes.push_back({house_.rooms[index].id, value});
  const int64_t house_time_s = has_measurement_ ? latest_measurement_.time_s
                                                : (fresh_ ? options_->now_s() : state_.last_step_s);
  if (Status s = store_->SaveReferences(house_.id, changes, house_time_s, options_->now_s());
      !s.ok()) {
    *error = StorageError(s);
    return false;
  }
  for (const auto& [index, value] : references) references_c_[index] = value;
  PublishLocked();
  return true;
}

bool HouseRuntime::PutForecast(ForecastKind kind, const ParsedForecast& forecast, ApiError* error) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const int64_t first_s = forecast.first_time_s();
  if (!fresh_ && first_s < state_.last_step_s - options_->max_backfill_s) {
    *error = ApiError{422, "before_horizon",
                      "the first point (" + FormatTime(first_s) +
                          ") is more than max_backfill_s before the last control step",
                      "/points/0/time"};
    return false;
  }
  const int64_t limit_s =
      options_->now_s() + options_->max_future_s + options_->max_forecast_ahead_s;
  std::vector<db::ForecastPointRecord> points;
  auto check = [&](size_t i, int64_t t) {
    if (t <= limit_s) return true;
    *error = ApiError{422, "time_in_future", FormatTime(t) + " is too far after the server's clock",
                      "/points/" + std::to_string(i) + "/time"};
    return false;
  };
  for (size_t i = 0; i < forecast.weather.size(); ++i) {
    const WeatherPoint& p = forecast.weather[i];
    if (!check(i, p.time_s)) return false;
    points.push_back({p.time_s, p.outdoor_temperature_k, p.solar_irradiance_w_m2});
  }
  for (size_t i = 0; i < forecast.prices.size(); ++i) {
    if (!check(i, forecast.prices[i].time_s)) return false;
    points.push_back({forecast.prices[i].time_s, forecast.prices[i].price_dkk_per_kwh, 0.0});
  }
  for (size_t i = 0; i < forecast.pv.size(); ++i) {
    if (!check(i, forecast.pv[i].time_s)) return false;
    points.push_back({forecast.pv[i].time_s, forecast.pv[i].pv_power_w, 0.0});
  }
  const int64_t now_s = options_->now_s();
  const int64_t issued_at_s = forecast.issued_at_s != 0 ? forecast.issued_at_s : now_s;
  if (Status s =
          store_->ReplaceForecast(house_.id, ForecastKindName(kind), issued_at_s, now_s, points);
      !s.ok()) {
    *error = StorageError(s);
    return false;
  }
  ReplaceFrom(&forecasts_.weather, forecast.weather);
  ReplaceFrom(&forecasts_.prices, forecast.prices);
  ReplaceFrom(&forecasts_.pv, forecast.pv);
  forecasts_.issued_at_s = std::max(forecasts_.issued_at_s, issued_at_s);
  return true;
}

bool HouseRuntime::RunStep(int64_t time_s, ApiError* error) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  if (!CheckTimeLocked(time_s, "/time", error)) return false;
  Measurement measurement;
  if (has_measurement_ && latest_measurement_.time_s <= time_s) {
    measurement = latest_measurement_;
  } else {
    measurement.time_s = 0;  // nothing known at or before the step: the loop sees no data
    measurement.room_temperature_k.assign(house_.rooms.size(), std::nullopt);
    measurement.valves_open.assign(house_.rooms.size(), std::nullopt);
  }
  const bool ok = StepLocked(time_s, measurement, error);
  PublishLocked();
  return ok;
}

}  // namespace heatmpc::api
