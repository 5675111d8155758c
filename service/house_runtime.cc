#include "service/house_runtime.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iterator>
#include <limits>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/excitation_schedule.h"
#include "core/control/frost_safe.h"
#include "core/control/grid_limits.h"
#include "core/signals/tariffs.h"
#include "service/series_catalogue.h"
#include "service/stored_sample.h"
#include "service/wire_grid_limits.h"
#include "service/wire_output.h"
#include "service/wire_schedule.h"

namespace heatmpc::service {
namespace {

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

// The stored sample at the same time, with the incoming fields on top.
Measurement Merged(Measurement stored, const Measurement& in) {
  auto take = [](auto* to, const auto& from) {
    if (from) *to = from;
  };
  for (size_t i = 0; i < stored.room_temperature_k.size() && i < in.room_temperature_k.size();
       ++i) {
    take(&stored.room_temperature_k[i], in.room_temperature_k[i]);
  }
  for (size_t i = 0; i < stored.valves_open.size() && i < in.valves_open.size(); ++i) {
    take(&stored.valves_open[i], in.valves_open[i]);
  }
  take(&stored.outdoor_temperature_k, in.outdoor_temperature_k);
  take(&stored.solar_irradiance_w_m2, in.solar_irradiance_w_m2);
  take(&stored.supply_temperature_k, in.supply_temperature_k);
  take(&stored.return_temperature_k, in.return_temperature_k);
  take(&stored.heat_pump_electric_power_w, in.heat_pump_electric_power_w);
  take(&stored.pv_power_w, in.pv_power_w);
  return stored;
}

bool HasRoomTemperature(const Measurement& m) {
  return std::any_of(m.room_temperature_k.begin(), m.room_temperature_k.end(),
                     [](const auto& t) { return t.has_value(); });
}

Status StorageError(const Status& s) {
  // A full database is the operator's to fix, not a defect: it keeps its own reason (507).
  if (s.reason() == "storage_full") return s;
  return Internal("could not store: " + s.message()).WithReason("storage_error");
}

// The last step's room statuses, stored as its "room_status" event so a restart or a
// model switch serves them (GET .../setpoints "rooms") until the next step. Kelvin and
// seconds, doubles exactly as computed.
std::string EncodeRoomStatuses(const std::vector<RoomStatus>& rooms) {
  nlohmann::json list = nlohmann::json::array();
  for (const RoomStatus& r : rooms) {
    list.push_back({{"comfort", RoomComfortName(r.comfort)},
                    {"temperature_k", r.temperature_k},
                    {"measured", r.measured},
                    {"deviation_k", r.deviation_k},
                    {"reason", r.reason},
                    {"until_s", r.until_s ? nlohmann::json(*r.until_s) : nlohmann::json(nullptr)}});
  }
  return list.dump();
}

// nullopt when text is not a list of room_count statuses (then the rooms wait for the
// next step, as before statuses were stored).
std::optional<std::vector<RoomStatus>> DecodeRoomStatuses(const std::string& text,
                                                          size_t room_count) {
  const nlohmann::json list = nlohmann::json::parse(text, nullptr, false);
  if (!list.is_array() || list.size() != room_count) return std::nullopt;
  std::vector<RoomStatus> rooms;
  for (const nlohmann::json& e : list) {
    if (!e.is_object() || !e.value("comfort", nlohmann::json()).is_string()) return std::nullopt;
    RoomStatus r;
    const std::string comfort = e["comfort"].get<std::string>();
    bool known = false;
    for (RoomComfort c :
         {RoomComfort::kUnknown, RoomComfort::kCold, RoomComfort::kOk, RoomComfort::kWarm}) {
      if (comfort == RoomComfortName(c)) {
        r.comfort = c;
        known = true;
      }
    }
    if (!known) return std::nullopt;
    const nlohmann::json &t = e.value("temperature_k", nlohmann::json()),
                         &d = e.value("deviation_k", nlohmann::json()),
                         &m = e.value("measured", nlohmann::json()),
                         &why = e.value("reason", nlohmann::json()),
                         &until = e.value("until_s", nlohmann::json());
    // An unknown room's figures may be NaN, which JSON stores as null.
    r.temperature_k = t.is_number() ? t.get<double>() : std::nan("");
    r.deviation_k = d.is_number() ? d.get<double>() : std::nan("");
    r.measured = m.is_boolean() && m.get<bool>();
    if (why.is_string()) r.reason = why.get<std::string>();
    if (until.is_number_integer()) r.until_s = until.get<int64_t>();
    rooms.push_back(std::move(r));
  }
  return rooms;
}

}  // namespace

double MeanRoomTemperatureK(const HouseConfig& house, const std::vector<RoomEstimate>& estimates) {
  return WeightedMean(house, estimates, false);
}

int64_t StaleAtReadFromWallS(const HouseSnapshot& s, const HouseConfig& house) {
  const auto stale_after_s = static_cast<int64_t>(house.operation.stale_after_s);
  const auto slot_s = static_cast<int64_t>(house.comfort_mpc.sample_time_s);
  return std::min(s.last_room_received_wall_s + stale_after_s,
                  s.last_step_wall_s + stale_after_s + slot_s);
}

Setpoints ServedSetpoints(const HouseSnapshot& s, const HouseConfig& house, int64_t now_wall_s) {
  if (s.last_step_s == 0) return s.setpoints;  // nothing computed yet: "initial"
  const double stale_after_s = house.operation.stale_after_s;
  const double slot_s = house.comfort_mpc.sample_time_s;
  const bool no_rooms =
      s.last_room_received_wall_s == 0 ||
      static_cast<double>(now_wall_s - s.last_room_received_wall_s) > stale_after_s;
  const bool no_steps =
      static_cast<double>(now_wall_s - s.last_step_wall_s) > stale_after_s + slot_s;
  const bool old_data = s.stale_by_data_time &&
                        static_cast<double>(now_wall_s - s.setpoints.valid_until_s) > stale_after_s;
  if (s.setpoints.stale || (!no_rooms && !no_steps && !old_data)) return s.setpoints;
  // The house's clock runs on with the wall clock since its last step; a house whose data
  // are old is told what to do now.
  int64_t house_now_s = s.last_step_s + std::max<int64_t>(0, now_wall_s - s.last_step_wall_s);
  if (old_data) house_now_s = std::max(house_now_s, now_wall_s);
  FrostSafeInputs in;
  in.slot_s = FloorToMultiple(house_now_s, static_cast<int64_t>(slot_s));
  for (const RoomEstimate& e : s.estimates) in.room_temperature_k.push_back(e.temperature_k);
  if (s.outdoor_temperature_k) in.outdoor_temperature_k = *s.outdoor_temperature_k;
  in.heat_pump_on = s.heat_pump_on;
  in.heat_pump_switched_s = s.heat_pump_switched_s;
  // The grid operator's locks and caps hold for frost-safe heating too.
  in.grid_limits = MergeGridLimits(house.grid_limits, s.grid_limits_pushed, in.slot_s - 3600,
                                   in.slot_s + 2 * 3600);
  const std::string since =
      no_rooms   ? (s.last_room_measurement_s > 0
                        ? "no room measurement since " + FormatTime(s.last_room_measurement_s)
                        : std::string("no room measurement received yet"))
      : no_steps ? "no control step since " + FormatTime(s.last_step_s)
                 : "the newest data are of " + FormatTime(s.last_step_s) +
                       ", more than the house's stale_after_s behind the server clock";
  return FrostSafeSetpoints(house, in, since + ": frost-safe heating");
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
      pool_(pool),
      latest_(house_) {}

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
  MutexLock lock(write_mutex_);
  if (Status s = RestoreReferencesLocked(); !s.ok()) return s;
  auto stored = store_->steps().LatestLoopState(house_.id);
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
    if (state_.plan) {
      // The plan was computed by the step of its slot; that step's row has the wall time.
      auto wall = store_->steps().StepComputedAt(house_.id, state_.plan->computed_at_s);
      if (!wall.ok()) return wall.status();
      plan_computed_wall_s_ = wall->value_or(0);
    }
    if (engine_->Fits(state_) && state_.last_step_s > 0) {
      // What the last step said about the rooms and its notes, served until the next step
      // instead of nothing (its events, stored with it).
      const int64_t step_s = state_.last_step_s;
      auto notes = store_->steps().Events(house_.id, "note", step_s, step_s + 1);
      if (!notes.ok()) return notes.status();
      std::vector<std::string> stored_notes;
      for (const db::EventRecord& e : *notes) stored_notes.push_back(e.message);
      notes_.insert(notes_.begin(), stored_notes.begin(), stored_notes.end());
      auto rooms = store_->steps().Events(house_.id, "room_status", step_s, step_s + 1);
      if (!rooms.ok()) return rooms.status();
      if (!rooms->empty()) {
        if (auto decoded = DecodeRoomStatuses(rooms->back().message, house_.rooms.size())) {
          rooms_ = std::move(*decoded);
        }
      }
    }
    if (!engine_->Fits(state_)) {
      // The house's rooms changed (PUT .../houses/{id}): the stored estimates are of another
      // model. Start over at the next sample; the history stays.
      const int64_t last_step_s = state_.last_step_s;
      state_ = engine_->InitialState(engine_->SlotStart(last_step_s));
      state_.last_step_s = last_step_s;
      notes_.push_back("estimators restarted: the stored state is of another set of rooms");
    }
  } else {
    state_ = engine_->InitialState(engine_->SlotStart(options_->now_s()));
  }
  // The newest value of every field, from the samples that can still count for a step.
  auto latest = store_->samples().LatestMeasurement(house_.id);
  if (!latest.ok()) return latest.status();
  if (*latest) {
    const int64_t back_s = static_cast<int64_t>(house_.operation.measurement_max_age_s) +
                           static_cast<int64_t>(engine_->slot_s());
    auto recent = store_->samples().Measurements(house_.id, (*latest)->time_s - back_s, INT64_MAX);
    if (!recent.ok()) return recent.status();
    for (const db::MeasurementRecord& record : *recent) {
      StatusOr<Measurement> m = DecodeStored(record.body);
      if (!m.ok()) {
        return Internal("house '" + house_.id + "': stored sample does not parse: " +
                        m.status().field() + " " + m.status().message());
      }
      latest_.Add(*m);
      if (HasRoomTemperature(*m)) {
        last_room_received_wall_s_ = std::max(last_room_received_wall_s_, record.received_at_s);
      }
    }
  }
  const int64_t anchor_s = latest_.newest_s() > 0 ? latest_.newest_s() : state_.last_step_s;
  for (ForecastKind kind : {ForecastKind::kWeather, ForecastKind::kPrices, ForecastKind::kPv}) {
    auto points = store_->forecasts().Forecast(house_.id, ForecastKindName(kind),
                                               anchor_s - ForecastBuffer::kKeepBehindS, INT64_MAX);
    if (!points.ok()) return points.status();
    for (const db::ForecastPointRecord& p : *points) {
      forecasts_.Restore(kind, p.time_s, p.value_a, p.value_b);
    }
    auto issued = store_->forecasts().ForecastIssuedAt(house_.id, ForecastKindName(kind));
    if (!issued.ok()) return issued.status();
    forecasts_.NoteIssued(*issued);
  }
  estimates_ = engine_->Estimates(state_);
  PublishLocked();
  // A sample acknowledged just before a crash may have opened a slot whose step never
  // committed: run it now so the house gets the setpoints it is owed.
  if (const int64_t newest_s = latest_.newest_s();
      newest_s > 0 && (fresh_ || engine_->SlotStart(newest_s) > state_.last_step_s)) {
    if (Status s = StepLocked(newest_s); !s.ok()) {
      return Internal("house '" + house_.id + "': catch-up step failed: " + s.message());
    }
  }
  return Status::Ok();
}

Status HouseRuntime::RestoreReferencesLocked() {
  // The default reference counts as set before any schedule, so a schedule governs it.
  manual_.assign(house_.rooms.size(), {KelvinFromCelsius(house_.comfort.default_reference_c),
                                       std::numeric_limits<int64_t>::min()});
  auto references = store_->forecasts().ReferencesWithTimes(house_.id);
  if (!references.ok()) return references.status();
  for (const auto& [room, stored] : *references) {
    if (int i = house_.RoomIndex(room); i >= 0) {
      manual_[i] = {KelvinFromCelsius(stored.reference_c), stored.house_time_s};
    }
  }
  schedule_ = ReferenceSchedule();
  schedule_.rooms.resize(house_.rooms.size());
  // The excitation day: the schedule is a function of this start and the time, so a
  // restart mid-day carries on where it was.
  excitation_start_s_.reset();
  if (auto body = store_->forecasts().ReferenceSetting(house_.id, "excitation"); !body.ok()) {
    return body.status();
  } else if (*body) {
    excitation_start_s_ = ParseTime(**body);
    if (!excitation_start_s_) notes_.push_back("stored excitation day ignored: not a time");
  }
  grid_limits_pushed_.clear();
  if (auto body = store_->forecasts().ReferenceSetting(house_.id, "grid_limits"); !body.ok()) {
    return body.status();
  } else if (*body) {
    StatusOr<nlohmann::json> json = ParseJsonBody(**body);
    Status parsed =
        json.ok() ? ParseGridLimits(*json, house_, &grid_limits_pushed_) : json.status();
    if (!parsed.ok()) {
      grid_limits_pushed_.clear();
      notes_.push_back("stored grid limits ignored: " + parsed.field() + " " + parsed.message());
    }
  }
  // Stored as the API gave them back; a house file replaced with other rooms may make a
  // stored setting invalid: it is then dropped with a note rather than blocking the house.
  for (const char* kind : {"schedule", "away"}) {
    auto body = store_->forecasts().ReferenceSetting(house_.id, kind);
    if (!body.ok()) return body.status();
    if (!*body) continue;
    StatusOr<nlohmann::json> json = ParseJsonBody(**body);
    Status parsed = json.ok() ? Status::Ok() : json.status();
    if (parsed.ok() && std::string(kind) == "schedule") {
      parsed = ParseSchedule(*json, house_, &schedule_);
    } else if (parsed.ok()) {
      AwayOverride away;
      parsed = ParseAway(*json, house_, &away);
      if (parsed.ok()) schedule_.away = away;
    }
    if (!parsed.ok()) {
      notes_.push_back(std::string("stored ") + kind + " ignored: " + parsed.field() + " " +
                       parsed.message());
    }
  }
  return Status::Ok();
}

int64_t HouseRuntime::HouseTimeLocked() const {
  return latest_.newest_s() > 0 ? latest_.newest_s()
                                : (fresh_ ? options_->now_s() : state_.last_step_s);
}

StatusOr<Measurement> HouseRuntime::DecodeStored(const std::string& body) const {
  return DecodeStoredSample(body, house_, options_->ranges);
}

StatusOr<std::vector<Measurement>> HouseRuntime::StoredSamples(int64_t from_s, int64_t to_s) const {
  auto records = store_->samples().Measurements(house_.id, from_s, to_s);
  if (!records.ok()) return StorageError(records.status());
  std::vector<Measurement> samples;
  samples.reserve(records->size());
  for (const db::MeasurementRecord& r : *records) {
    StatusOr<Measurement> m = DecodeStored(r.body);
    if (!m.ok()) {
      return Internal("stored sample at " + FormatTime(r.time_s) +
                      " does not parse: " + m.status().field() + " " + m.status().message());
    }
    samples.push_back(std::move(m).value());
  }
  return samples;
}

std::shared_ptr<const HouseSnapshot> HouseRuntime::snapshot() const {
  MutexLock lock(snapshot_mutex_);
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
  s->rooms = rooms_;
  s->following = state_.following;
  s->stale_by_data_time = !options_->accept_past_data;
  s->plan = state_.plan;
  s->plan_computed_wall_s = state_.plan ? plan_computed_wall_s_ : 0;
  s->estimates = estimates_;
  s->estimate_time_s = state_.ekf.time_s;
  for (double k : ReferencesInForce(schedule_, manual_, HouseTimeLocked())) {
    s->references_c.push_back(CelsiusForOutput(k));
  }
  s->schedule = schedule_;
  s->grid_limits_pushed = grid_limits_pushed_;
  s->last_step_s = fresh_ ? 0 : state_.last_step_s;
  s->last_step_wall_s = last_step_wall_s_;
  s->last_measurement_s = latest_.newest_s();
  s->last_room_received_wall_s = last_room_received_wall_s_;
  s->last_room_measurement_s = latest_.newest_room_s();
  s->outdoor_temperature_k =
      latest_.At(latest_.newest_s(), 86400.0 * 3650, nullptr).outdoor_temperature_k;
  s->heat_pump_on = state_.heat_pump_on;
  s->heat_pump_switched_s = state_.heat_pump_switched_s;
  s->steps_run = steps_run_;
  s->advisory = advisory_.load();
  s->excitation_start_s = excitation_start_s_;
  s->storage_error = storage_error_;
  MutexLock lock(snapshot_mutex_);
  snapshot_ = std::move(s);
}

Status HouseRuntime::CheckTimeLocked(int64_t time_s, const std::string& field) const {
  const int64_t now_s = options_->now_s();
  if (time_s > now_s + options_->max_future_s) {
    return InvalidArgument(FormatTime(time_s) + " is more than " +
                           std::to_string(options_->max_future_s) +
                           " s after the server's clock (" + FormatTime(now_s) + ")")
        .WithReason("time_in_future")
        .WithField(field);
  }
  return CheckNotTooOldLocked(time_s, field);
}

Status HouseRuntime::CheckNotTooOldLocked(int64_t time_s, const std::string& field) const {
  const int64_t now_s = options_->now_s();
  if (time_s < options_->earliest_time_s) {
    return InvalidArgument(FormatTime(time_s) + " is before " +
                           FormatTime(options_->earliest_time_s) +
                           ", before any plausible operation: check the client's clock")
        .WithReason("time_too_early")
        .WithField(field);
  }
  if (fresh_ && !options_->accept_past_data && time_s < now_s - options_->retention_s) {
    return InvalidArgument(FormatTime(time_s) + " is more than " +
                           std::to_string(options_->retention_s / 86400) +
                           " days before the server's clock (" + FormatTime(now_s) +
                           ") and the house has no history yet: check the client's clock "
                           "(replays and simulations run the server with --replay)")
        .WithReason("time_too_early")
        .WithField(field);
  }
  if (!fresh_ && time_s < state_.last_step_s - options_->max_backfill_s) {
    return InvalidArgument(
               FormatTime(time_s) + " is more than " + std::to_string(options_->max_backfill_s) +
               " s before the house's last control step (" + FormatTime(state_.last_step_s) + ")")
        .WithReason("before_horizon")
        .WithField(field);
  }
  return Status::Ok();
}

Status HouseRuntime::AddMeasurements(std::vector<Measurement> samples,
                                     const std::vector<std::string>& pointers,
                                     MeasurementsOutcome* outcome) {
  *outcome = MeasurementsOutcome();
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  for (size_t i = 0; i < samples.size(); ++i) {
    if (Status s = CheckTimeLocked(samples[i].time_s, pointers[i] + "/time"); !s.ok()) return s;
  }
  for (const Measurement& m : samples) {
    if (fresh_ || engine_->SlotStart(m.time_s) > state_.last_step_s) {
      if (Status s = AdmitStepLocked(); !s.ok()) return s;
      break;
    }
  }
  // In time order; one time twice in one request merges as if posted one after the other.
  std::vector<size_t> order(samples.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return samples[a].time_s < samples[b].time_s; });
  std::vector<Measurement> merged;
  for (size_t i : order) {
    if (!merged.empty() && merged.back().time_s == samples[i].time_s) {
      merged.back() = Merged(std::move(merged.back()), samples[i]);
      continue;
    }
    // A sample already stored at this time: merge into it, field by field.
    auto stored =
        store_->samples().Measurements(house_.id, samples[i].time_s, samples[i].time_s + 1);
    if (!stored.ok()) return StorageError(stored.status());
    if (!stored->empty()) {
      StatusOr<Measurement> old = DecodeStored(stored->front().body);
      if (!old.ok()) return Internal("the stored sample does not parse: " + old.status().message());
      merged.push_back(Merged(std::move(*old), samples[i]));
    } else {
      merged.push_back(std::move(samples[i]));
    }
  }
  std::vector<db::MeasurementRecord> records;
  for (const Measurement& m : merged) {
    records.push_back(
        {m.time_s, EncodeStoredSample(m, house_), SeriesValuesOfSample(house_, m), 0});
  }
  const int64_t now_s = options_->now_s();
  // Samples that open a slot are stored in their step's transaction (one commit, one fsync
  // per slot; a failed step stores nothing of the request). Others commit on their own.
  const bool steps =
      std::any_of(merged.begin(), merged.end(), [&](const Measurement& m) REQUIRES(write_mutex_) {
        return fresh_ || engine_->SlotStart(m.time_s) > state_.last_step_s;
      });
  db::SampleBatch batch{std::move(records), SampleSeriesNames(house_), now_s};
  if (!steps) {
    if (Status s = store_->samples().AddMeasurements(house_.id, batch.samples,
                                                     batch.replaced_series, now_s);
        !s.ok()) {
      storage_error_ = s.message();
      PublishLocked();
      return StorageError(s);
    }
    storage_error_.clear();
  }
  const LatestValues latest_before = latest_;
  const int64_t room_received_before = last_room_received_wall_s_;
  if (steps) pending_samples_ = &batch;
  // Stored (or about to be, with the step) from here on. Each sample joins the newest
  // values just before its own step, as if the request's samples had been posted one by
  // one: a step must not see a later sample's values (LatestValues::At leaves a value newer
  // than the step out, so a backfill of several slots would step each but the last stale).
  auto take = [&](const Measurement& m) REQUIRES(write_mutex_) {
    latest_.Add(m);
    if (HasRoomTemperature(m)) last_room_received_wall_s_ = now_s;
  };
  for (size_t k = 0; k < merged.size(); ++k) {
    const Measurement& m = merged[k];
    take(m);
    const int64_t slot_s = engine_->SlotStart(m.time_s);
    if (fresh_ || slot_s > state_.last_step_s) {
      if (Status s = StepLocked(m.time_s); !s.ok()) {
        if (pending_samples_ != nullptr) {  // the samples were not stored either
          pending_samples_ = nullptr;
          latest_ = latest_before;
          last_room_received_wall_s_ = room_received_before;
        } else {  // stored with an earlier step: the rest count for the next steps
          for (size_t rest = k + 1; rest < merged.size(); ++rest) take(merged[rest]);
        }
        PublishLocked();
        return s;
      }
      ++outcome->steps_run;
    } else if (slot_s < state_.last_step_s) {
      outcome->warnings.push_back(
          "the sample at " + FormatTime(m.time_s) +
          " is older than the house's last control step (" + FormatTime(state_.last_step_s) +
          "): stored for history and KPIs, but it cannot step; if the house's clock is wrong, "
          "rewind it (POST .../clock/rewind)");
    }
  }
  pending_samples_ = nullptr;
  PublishLocked();
  return Status::Ok();
}

Status HouseRuntime::DeleteMeasurements(int64_t from_s, int64_t to_s, int64_t* deleted) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  const int64_t at_s = std::max<int64_t>(from_s, state_.last_step_s);
  const db::EventRecord event{at_s, "samples_deleted",
                              "samples from " + FormatTime(from_s) + " to " + FormatTime(to_s) +
                                  " deleted at " + FormatTime(options_->now_s())};
  if (Status s = store_->samples().DeleteMeasurements(house_.id, from_s, to_s,
                                                      SampleSeriesNames(house_), event, deleted);
      !s.ok()) {
    return StorageError(s);
  }
  // What remains may hold older values of the deleted fields: rebuild from the store.
  latest_.Clear();
  auto recent = store_->samples().Measurements(
      house_.id, to_s - static_cast<int64_t>(house_.operation.measurement_max_age_s) - 86400,
      INT64_MAX);
  if (!recent.ok()) return StorageError(recent.status());
  for (const db::MeasurementRecord& r : *recent) {
    if (StatusOr<Measurement> m = DecodeStored(r.body); m.ok()) latest_.Add(*m);
  }
  PublishLocked();
  return Status::Ok();
}

Status HouseRuntime::Rewind(int64_t to_s) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  const db::EventRecord event{
      to_s, "clock_rewound",
      "clock rewound from " + FormatTime(std::max(state_.last_step_s, latest_.newest_s())) +
          " to before " + FormatTime(to_s) + " at " + FormatTime(options_->now_s())};
  if (Status s = store_->houses().Rewind(house_.id, to_s, event); !s.ok()) return StorageError(s);
  // Resume from the newest state stored before to_s, or as a fresh house.
  auto stored = store_->steps().LatestLoopState(house_.id);
  if (!stored.ok()) return StorageError(stored.status());
  if (*stored) {
    auto decoded = engine_->Decode((*stored)->state);
    if (!decoded.ok())
      return Internal("stored loop state does not decode: " + decoded.status().message());
    state_ = std::move(decoded).value();
    fresh_ = false;
  } else {
    state_ = engine_->InitialState(engine_->SlotStart(options_->now_s()));
    fresh_ = true;
  }
  latest_.Clear();
  last_room_received_wall_s_ = 0;
  auto recent = store_->samples().Measurements(
      house_.id, to_s - static_cast<int64_t>(house_.operation.measurement_max_age_s) - 86400, to_s);
  if (!recent.ok()) return StorageError(recent.status());
  for (const db::MeasurementRecord& r : *recent) {
    if (StatusOr<Measurement> m = DecodeStored(r.body); m.ok()) latest_.Add(*m);
  }
  notes_.clear();
  rooms_.clear();
  estimates_ = engine_->Estimates(state_);
  PublishLocked();
  return Status::Ok();
}

TariffConfig HouseRuntime::tariffs() const {
  MutexLock lock(tariffs_mutex_);
  return tariffs_override_ ? *tariffs_override_ : house_.forecast_sources.tariffs;
}

void HouseRuntime::SetTariffs(std::optional<TariffConfig> tariffs) {
  MutexLock lock(tariffs_mutex_);
  tariffs_override_ = std::move(tariffs);
}

HouseConfig HouseRuntime::HouseWithTariffs() const {
  HouseConfig house = house_;
  house.forecast_sources.tariffs = tariffs();
  return house;
}

ControlStepInputs HouseRuntime::InputsLocked(int64_t time_s,
                                             std::vector<std::string>* left_out) const {
  ControlStepInputs in;
  in.time_s = time_s;
  // The newest value of each field, if recent enough (home automation posts per sensor).
  if (latest_.newest_s() > 0) {
    in.measurement = latest_.At(time_s, house_.operation.measurement_max_age_s, left_out);
  } else {
    in.measurement.time_s = 0;  // nothing known at or before the step: the loop sees no data
    in.measurement.room_temperature_k.assign(house_.rooms.size(), std::nullopt);
    in.measurement.valves_open.assign(house_.rooms.size(), std::nullopt);
  }
  in.forecasts = forecasts_.WindowFor(engine_->SlotStart(time_s));
  // The references in force at the slot, and over the horizon when there is a schedule
  // (without one the loop holds the current ones, as it always did).
  const int64_t slot_s = engine_->SlotStart(time_s);
  in.references_k = ReferencesInForce(schedule_, manual_, slot_s);
  in.tariffs = tariffs();
  in.excitation_start_s = excitation_start_s_;
  // The grid operator's limits over the flex horizon from the slot's hour, and an hour more
  // (the loop needs the limits of every step it plans).
  const int64_t hour_s = FloorToMultiple(slot_s, int64_t{3600});
  const int64_t horizon_s = static_cast<int64_t>(house_.flex_mpc.horizon_steps) *
                            std::llround(house_.flex_mpc.sample_time_s);
  in.grid_limits =
      MergeGridLimits(house_.grid_limits, grid_limits_pushed_, hour_s, hour_s + horizon_s + 3600);
  if (!schedule_.empty()) {
    const int64_t period_s = std::llround(engine_->slot_s());
    const int slots = static_cast<int>(house_.flex_mpc.horizon_steps *
                                       std::llround(house_.flex_mpc.sample_time_s) / period_s) +
                      1;
    in.reference_trajectory_k = ReferenceTrajectory(schedule_, manual_, slot_s, period_s, slots);
  }
  return in;
}

StatusOr<ControlStepResult> HouseRuntime::RunEngineLocked(const ControlStepInputs& inputs,
                                                          int64_t slot_s, ControlLoopState* next,
                                                          double* step_s) {
  std::optional<StatusOr<ControlStepResult>> result;
  std::string exception;  // what the engine threw, if it did
  // The fail-safe step's start, read here, under write_mutex_ (the task runs on a worker
  // thread, which the analysis cannot see holding it; the lock does outlive the task).
  const ControlLoopState* const last_state = fresh_ ? nullptr : &state_;
  pool_->Run([&] {
    const auto start = std::chrono::steady_clock::now();
    // CPU time of this worker thread: what capacity planning needs (wall time also counts
    // waiting for the CPU on a busy machine).
    timespec cpu_start{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu_start);
    // The barrier: a defect in one house's step (a solver, the loop) must not end the
    // process and every other house with it. The house gets the fail-safe setpoint.
    try {
      result.emplace(engine_->Step(inputs, next));
    } catch (const std::exception& e) {
      exception = e.what();
    } catch (...) {
      exception = "unknown exception";
    }
    if (!exception.empty()) {
      *next = last_state != nullptr ? *last_state : engine_->InitialState(slot_s);
      try {
        result.emplace(engine_->FailSafeStep(inputs, next, "internal error: " + exception));
      } catch (const std::exception& e) {
        result.emplace(Internal("the fail-safe step failed too: " + std::string(e.what())));
      } catch (...) {
        result.emplace(Internal("the fail-safe step failed too"));
      }
    }
    *step_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    timespec cpu_end{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu_end);
    const double cpu_s = static_cast<double>(cpu_end.tv_sec - cpu_start.tv_sec) +
                         1e-9 * static_cast<double>(cpu_end.tv_nsec - cpu_start.tv_nsec);
    // The ControlLoop runs the flex MPC (hourly layer) at the start of each of its periods.
    const int64_t flex_period_s = std::max<int64_t>(1, std::llround(house_.flex_mpc.sample_time_s));
    metrics_->ObserveStepCpu(slot_s % flex_period_s == 0, cpu_s);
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
  return std::move(*result);
}

Status HouseRuntime::AdmitStepLocked() const {
  if (!pool_->WouldWaitBeyond(options_->max_queued_steps)) return Status::Ok();
  metrics_->ObserveOverload();
  return Unavailable(std::to_string(pool_->queued()) +
                     " control steps are waiting for a solver (limit " +
                     std::to_string(options_->max_queued_steps) +
                     "): nothing was stored; send the request again after Retry-After seconds")
      .WithReason("overloaded");
}

Status HouseRuntime::StepLocked(int64_t time_s) {
  const int64_t slot_s = engine_->SlotStart(time_s);
  if (!fresh_ && slot_s <= state_.last_step_s) {
    return FailedPrecondition("the slot starting " + FormatTime(slot_s) +
                              " is at or before the last control step (" +
                              FormatTime(state_.last_step_s) +
                              "); issued setpoints are never rewritten")
        .WithReason("slot_already_stepped");
  }
  ControlLoopState next = fresh_ ? engine_->InitialState(slot_s) : state_;
  double step_s = 0.0;
  std::vector<std::string> left_out;
  const ControlStepInputs inputs = InputsLocked(time_s, &left_out);
  std::vector<double> references_c;  // the references this step used, for history
  for (double k : inputs.references_k) references_c.push_back(CelsiusForOutput(k));
  StatusOr<ControlStepResult> result = RunEngineLocked(inputs, slot_s, &next, &step_s);
  if (!result.ok()) {
    const Status& s = result.status();
    if (s.code() == StatusCode::kFailedPrecondition) {
      return FailedPrecondition(s.message()).WithReason("slot_already_stepped");
    }
    return Internal(s.message()).WithReason("control_step_failed");
  }
  ControlStepResult& r = *result;
  if (!left_out.empty()) {
    std::string note =
        "inputs left out (older than " +
        std::to_string(static_cast<int>(house_.operation.measurement_max_age_s / 60)) +
        " min or never sent): ";
    for (size_t i = 0; i < left_out.size(); ++i) note += (i ? ", " : "") + left_out[i];
    r.notes.push_back(note);
  }
  const int64_t now_s = options_->now_s();
  db::StepRecord record;
  record.time_s = slot_s;
  record.computed_at_s = now_s;
  record.setpoints = r.setpoints;
  record.loop_state = engine_->Encode(next);
  if (r.hourly_ran && r.plan) {
    record.plan = BudgetJson(r.plan, now_s).dump();
    record.plan_computed_at_s = r.plan->computed_at_s;
  }
  const Setpoints& sp = r.setpoints;
  record.values = SeriesValuesOfStep(
      house_, {&sp, &references_c, &r.estimates, next.plan ? &*next.plan : nullptr, slot_s});
  const bool fallback = sp.source == SetpointSource::kFallback;
  if (fallback) record.events.push_back({slot_s, "fallback", sp.reason});
  if (sp.stale) record.events.push_back({slot_s, "stale", sp.reason});
  if (excitation_start_s_) {
    // The day's edges in history, from the slots stepped: the same after a restart.
    const ExcitationSchedule day(house_.id, static_cast<int>(house_.rooms.size()),
                                 *excitation_start_s_, std::llround(engine_->slot_s()));
    const bool was = !fresh_ && day.Active(state_.last_step_s), is = day.Active(slot_s);
    if (is && !was) {
      record.events.push_back({slot_s, "excitation_started",
                               "excitation day from " + FormatTime(day.start_s()) + " to " +
                                   FormatTime(day.end_s()) + ": staggered valve openings"});
    } else if (was && !is) {
      record.events.push_back(
          {slot_s, "excitation_ended", "excitation day ended at " + FormatTime(day.end_s())});
    }
  }
  for (const std::string& note : r.notes) record.events.push_back({slot_s, "note", note});
  if (!r.rooms.empty()) {
    record.events.push_back({slot_s, "room_status", EncodeRoomStatuses(r.rooms)});
  }
  // Each actuator that starts or stops following is an event (docs/installation.md).
  for (size_t i = 0; i < r.following.actuators.size(); ++i) {
    const ActuatorFollowing& a = r.following.actuators[i];
    const bool before =
        i < state_.following.actuators.size() && state_.following.actuators[i].not_following;
    if (a.not_following && !before) {
      record.events.push_back({slot_s, "not_following", a.actuator + ": " + a.reason});
    } else if (!a.not_following && before) {
      record.events.push_back({slot_s, "following", a.actuator + " follows again"});
    }
  }
  if (Status s = store_->steps().SaveStep(house_.id, record, pending_samples_); !s.ok()) {
    storage_error_ = s.message();
    return StorageError(s);
  }
  pending_samples_ = nullptr;
  storage_error_.clear();
  state_ = std::move(next);
  fresh_ = false;
  notes_ = r.notes;
  rooms_ = r.rooms;
  estimates_ = r.estimates;
  setpoints_computed_at_s_ = now_s;
  last_step_wall_s_ = now_s;
  if (r.hourly_ran && r.plan) plan_computed_wall_s_ = now_s;
  ++steps_run_;
  forecasts_.DropBefore(slot_s - ForecastBuffer::kKeepBehindS);
  metrics_->ObserveStep(house_.id, step_s, fallback);
  return Status::Ok();
}

Status HouseRuntime::SetReferences(const std::vector<std::pair<int, double>>& references) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  std::vector<db::ReferenceRecord> changes;
  for (const auto& [index, value] : references) changes.push_back({house_.rooms[index].id, value});
  const int64_t house_time_s = HouseTimeLocked();
  if (Status s =
          store_->forecasts().SaveReferences(house_.id, changes, house_time_s, options_->now_s());
      !s.ok()) {
    return StorageError(s);
  }
  for (const auto& [index, value] : references) {
    manual_[index] = {KelvinFromCelsius(value), house_time_s};
  }
  PublishLocked();
  return Status::Ok();
}

Status HouseRuntime::SetSchedule(const ReferenceSchedule& schedule) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  ReferenceSchedule next = schedule;
  next.rooms.resize(house_.rooms.size());
  next.away = schedule_.away;
  // The REST parser (wire_schedule.cc) has checked the body field by field; this is the
  // core's own guard. Its paths index rooms by house order, so the answer blames /rooms.
  if (FieldProblems problems =
          ValidateReferenceSchedule(next, static_cast<int>(house_.rooms.size()));
      !problems.empty()) {
    return InvalidArgument(JoinProblems(problems))
        .WithReason("invalid_schedule")
        .WithField("/rooms");
  }
  const int64_t house_time_s = HouseTimeLocked();
  const std::string body = ScheduleJson(next, house_).dump();
  if (Status s = store_->forecasts().SaveReferenceSetting(house_.id, "schedule", body, house_time_s,
                                                          options_->now_s(),
                                                          {house_time_s, "schedule_set", body});
      !s.ok()) {
    return StorageError(s);
  }
  schedule_ = std::move(next);
  PublishLocked();
  return Status::Ok();
}

Status HouseRuntime::SetAway(const std::optional<AwayOverride>& away) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  const int64_t house_time_s = HouseTimeLocked();
  if (away && away->until_s <= house_time_s) {
    return InvalidArgument("must be after the house's clock (" + FormatTime(house_time_s) + ")")
        .WithReason("until_in_past")
        .WithField("/until");
  }
  std::optional<std::string> body;
  if (away) body = AwayJson(*away, house_).dump();
  const db::EventRecord event{house_time_s, away ? "away_set" : "away_cleared", body.value_or("")};
  if (Status s = store_->forecasts().SaveReferenceSetting(house_.id, "away", body, house_time_s,
                                                          options_->now_s(), event);
      !s.ok()) {
    return StorageError(s);
  }
  schedule_.away = away;
  PublishLocked();
  return Status::Ok();
}

Status HouseRuntime::SetGridLimits(const std::vector<GridLimitInterval>& intervals) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  const int64_t house_time_s = HouseTimeLocked();
  const std::string body = nlohmann::json{{"intervals", GridLimitIntervalsJson(intervals)}}.dump();
  const db::EventRecord event{house_time_s, "grid_limits_set", body};
  std::optional<std::string> stored;
  if (!intervals.empty()) stored = body;
  if (Status s = store_->forecasts().SaveReferenceSetting(house_.id, "grid_limits", stored,
                                                          house_time_s, options_->now_s(), event);
      !s.ok()) {
    return StorageError(s);
  }
  grid_limits_pushed_ = intervals;
  PublishLocked();
  return Status::Ok();
}

Status HouseRuntime::RequestExcitation(int64_t start_s) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  const int64_t house_time_s = HouseTimeLocked();
  const int64_t slot_s = std::llround(engine_->slot_s());
  if (start_s < house_time_s - slot_s) {
    return InvalidArgument("must be at most one slot (" + std::to_string(slot_s) +
                           " s) before the house's clock (" + FormatTime(house_time_s) + ")")
        .WithReason("start_in_past")
        .WithField("/start");
  }
  if (start_s > house_time_s + kExcitationMaxAheadS) {
    return InvalidArgument("must be at most " + std::to_string(kExcitationMaxAheadS / 86400) +
                           " days after the house's clock (" + FormatTime(house_time_s) + ")")
        .WithReason("start_too_far")
        .WithField("/start");
  }
  const std::string body = FormatTime(start_s);
  if (Status s = store_->forecasts().SaveReferenceSetting(
          house_.id, "excitation", body, house_time_s, options_->now_s(),
          {house_time_s, "excitation_requested", "excitation day from " + body + " requested"});
      !s.ok()) {
    return StorageError(s);
  }
  excitation_start_s_ = start_s;
  PublishLocked();
  return Status::Ok();
}

Status HouseRuntime::CancelExcitation() {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  if (!excitation_start_s_) {
    return NotFound("no excitation day is requested").WithReason("no_excitation_day");
  }
  const int64_t house_time_s = HouseTimeLocked();
  const ExcitationSchedule day(house_.id, static_cast<int>(house_.rooms.size()),
                               *excitation_start_s_, std::llround(engine_->slot_s()));
  // Under way when the last slot stepped lies inside the day; the next step runs as always.
  const bool under_way = !fresh_ && day.Active(state_.last_step_s);
  const bool finished = !fresh_ && state_.last_step_s >= day.end_s();
  const db::EventRecord event =
      under_way ? db::EventRecord{house_time_s, "excitation_ended",
                                  "excitation day cancelled at " + FormatTime(house_time_s)}
      : finished
          ? db::EventRecord{house_time_s, "excitation_cleared",
                            "the finished excitation day of " + FormatTime(day.start_s()) +
                                " was cleared"}
          : db::EventRecord{house_time_s, "excitation_cancelled",
                            "excitation day from " + FormatTime(day.start_s()) + " cancelled"};
  if (Status s = store_->forecasts().SaveReferenceSetting(house_.id, "excitation", std::nullopt,
                                                          house_time_s, options_->now_s(), event);
      !s.ok()) {
    return StorageError(s);
  }
  excitation_start_s_.reset();
  PublishLocked();
  return Status::Ok();
}

Status HouseRuntime::PutForecast(ForecastKind kind, const ParsedForecast& forecast) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  if (Status s = CheckNotTooOldLocked(forecast.first_time_s(), "/points/0/time"); !s.ok()) {
    return s;
  }
  const int64_t limit_s =
      options_->now_s() + options_->max_future_s + options_->max_forecast_ahead_s;
  std::vector<db::ForecastPointRecord> points;
  auto check = [&](size_t i, int64_t t) {
    if (t <= limit_s) return Status::Ok();
    return InvalidArgument(FormatTime(t) + " is too far after the server's clock")
        .WithReason("time_in_future")
        .WithField("/points/" + std::to_string(i) + "/time");
  };
  for (size_t i = 0; i < forecast.weather.size(); ++i) {
    const WeatherPoint& p = forecast.weather[i];
    if (Status s = check(i, p.time_s); !s.ok()) return s;
    points.push_back({p.time_s, p.outdoor_temperature_k, p.solar_irradiance_w_m2});
  }
  // Uploaded spot prices get the house's tariffs as fetched ones do (docs/prices.md, "The
  // bill's price"): what is stored is always the bill's price.
  const TariffConfig tariffs = this->tariffs();
  for (size_t i = 0; i < forecast.prices.size(); ++i) {
    if (Status s = check(i, forecast.prices[i].time_s); !s.ok()) return s;
    const double price = forecast.prices[i].price_dkk_per_kwh;
    points.push_back({forecast.prices[i].time_s,
                      tariffs.uploaded_prices_are_spot
                          ? BillPriceDkkPerKwh(price, forecast.prices[i].time_s, tariffs)
                          : price,
                      0.0});
  }
  for (size_t i = 0; i < forecast.pv.size(); ++i) {
    if (Status s = check(i, forecast.pv[i].time_s); !s.ok()) return s;
    points.push_back({forecast.pv[i].time_s, forecast.pv[i].pv_power_w, 0.0});
  }
  const int64_t now_s = options_->now_s();
  const int64_t issued_at_s = forecast.issued_at_s != 0 ? forecast.issued_at_s : now_s;
  if (Status s = store_->forecasts().ReplaceForecast(house_.id, ForecastKindName(kind), issued_at_s,
                                                     now_s, points);
      !s.ok()) {
    return StorageError(s);
  }
  forecasts_.Replace(forecast);
  forecasts_.NoteIssued(issued_at_s);
  return Status::Ok();
}

Status HouseRuntime::RunStep(int64_t time_s) {
  MutexLock lock(write_mutex_);
  if (retired_) return RetiredError();
  if (Status s = CheckTimeLocked(time_s, "/time"); !s.ok()) return s;
  if (!fresh_ && engine_->SlotStart(time_s) <= state_.last_step_s) {
    // Already stepped: StepLocked answers slot_already_stepped without a solve.
  } else if (Status s = AdmitStepLocked(); !s.ok()) {
    return s;
  }
  Status s = StepLocked(time_s);
  PublishLocked();
  return s;
}

void HouseRuntime::SetAdvisory(bool advisory) {
  MutexLock lock(write_mutex_);
  advisory_.store(advisory);
  PublishLocked();
}

void HouseRuntime::Retire() {
  MutexLock lock(write_mutex_);
  retired_ = true;
}

void HouseRuntime::Unretire() {
  MutexLock lock(write_mutex_);
  retired_ = false;
}

Status HouseRuntime::RetiredError() const {
  return FailedPrecondition("house '" + house_.id +
                            "' was replaced or deleted while this request waited; send it again")
      .WithReason("house_replaced");
}

StatusOr<ForecastReading> HouseRuntime::ReadForecast(ForecastKind kind, int64_t from_s,
                                                     int64_t to_s) const {
  auto points = store_->forecasts().Forecast(house_.id, ForecastKindName(kind), from_s, to_s);
  if (!points.ok()) return Internal("could not read the forecast: " + points.status().message());
  auto issued = store_->forecasts().ForecastIssuedAt(house_.id, ForecastKindName(kind));
  if (!issued.ok()) return Internal("could not read the forecast: " + issued.status().message());
  return ForecastReading{*issued, std::move(*points)};
}

}  // namespace heatmpc::service
