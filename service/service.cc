#include "service/service.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/common/time.h"
#include "core/io/house_file.h"
#include "service/series_catalogue.h"

namespace heatmpc::service {

Service::Service(ServiceOptions options, std::unique_ptr<db::Store> store,
                 ControlEngineFactory factory)
    : options_(std::move(options)),
      store_(std::move(store)),
      factory_(std::move(factory)),
      pool_(options_.step_workers),
      started_(std::chrono::steady_clock::now()) {
  fit_jobs_ = std::make_unique<service::FitJobs>(
      [this](db::FitJobRecord job, const std::atomic<bool>& cancelled) {
        RunFitJob(std::move(job), cancelled);
      });
  if (options_.identify_at_minute >= 0) nightly_ = std::thread([this] { NightlyLoop(); });
}

Service::~Service() {
  {
    MutexLock lock(nightly_mutex_);
    stopping_ = true;
  }
  nightly_wake_.notify_all();
  if (nightly_.joinable()) nightly_.join();
  fit_jobs_.reset();  // waits for a running fit; it uses the houses and the store
  {
    MutexLock lock(retention_mutex_);
    retention_stopping_ = true;
  }
  retention_wake_.notify_all();
  if (retention_thread_.joinable()) retention_thread_.join();
}

Status Service::ThinOnce(int64_t max_days, int64_t* days_thinned) {
  *days_thinned = 0;
  for (const std::shared_ptr<HouseRuntime>& house : Houses()) {
    auto s = house->snapshot();
    // The house's own clock: a replay in 2021 thins by its time, and a house whose data
    // stopped keeps its last window (what it needs to resume) however long it sleeps.
    const int64_t newest_s = std::max(s->last_step_s, s->last_measurement_s);
    if (newest_s == 0) continue;
    std::vector<std::string> names;
    for (const SeriesInfo& info : SeriesCatalogue(house->house())) {
      if (info.origin != SeriesOrigin::kForecast) names.push_back(info.name);
    }
    for (;;) {
      {
        MutexLock lock(retention_mutex_);
        if (retention_stopping_) return Status::Ok();
      }
      if (max_days > 0 && *days_thinned >= max_days) return Status::Ok();
      db::ThinLimits limits;
      limits.rows_before_s = newest_s - options_.retention_s;
      limits.points_before_s = newest_s - std::min(options_.retention_s, options_.full_points_s);
      limits.snapshots_before_s =
          newest_s - std::min(options_.retention_s, options_.full_snapshots_s);
      db::ThinReport report;
      const auto start = std::chrono::steady_clock::now();
      if (Status st = store_->samples().ThinDay(house->house().id, names, limits, &report);
          !st.ok()) {
        return st;
      }
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      if (report.day_s == 0) break;
      ++*days_thinned;
      // Let waiting writers (samples, steps) take the database between two days.
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      if (options_.log_info) {
        options_.log_info("retention: house '" + house->house().id + "': thinned " +
                          FormatTime(report.day_s).substr(0, 10) + " (" +
                          std::to_string(report.points_thinned) +
                          " points to quarter-hour means, " + std::to_string(report.rows_deleted) +
                          " rows deleted, " + std::to_string(std::lround(ms)) + " ms)");
      }
    }
  }
  return Status::Ok();
}

void Service::StartRetention() {
  if (retention_thread_.joinable()) return;
  retention_thread_ = std::thread([this] {
    MutexLock lock(retention_mutex_);
    while (!retention_stopping_) {
      lock.Unlock();
      int64_t days = 0;
      if (Status s = ThinOnce(0, &days); !s.ok() && options_.log_error) {
        // A full disk can fail thinning too; it retries at the next interval.
        options_.log_error("retention: thinning failed: " + s.message());
      }
      lock.Lock();
      const auto deadline =
          std::chrono::steady_clock::now() + std::chrono::seconds(options_.retention_interval_s);
      while (!retention_stopping_ && lock.WaitUntil(retention_wake_, deadline)) {
      }
    }
  });
}

double Service::uptime_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

StatusOr<std::shared_ptr<HouseRuntime>> Service::OpenRuntime(const HouseConfig& house) {
  auto engine = factory_(house);
  if (!engine.ok()) return engine.status();
  auto runtime = HouseRuntime::Open(house, std::move(engine).value(), store_.get(), &options_,
                                    &metrics_, &pool_);
  if (!runtime.ok()) return runtime.status();
  std::shared_ptr<HouseRuntime> shared(std::move(runtime).value());
  if (Status s = ApplyModel(shared.get()); !s.ok()) return s;
  return shared;
}

Status Service::LoadStoredHouses() {
  // A fit that was queued or running when the server stopped changed nothing (a version is
  // stored in one transaction at its end): say so on the job.
  int interrupted = 0;
  if (Status s = store_->houses().FailUnfinishedFitJobs(
          options_.now_s(),
          "interrupted: the server stopped before the fit finished; nothing changed", &interrupted);
      !s.ok()) {
    return s;
  }
  auto stored = store_->houses().Houses();
  if (!stored.ok()) return stored.status();
  for (const db::StoredHouse& h : *stored) {
    // Houses stored before model versions existed ran as active houses.
    if (Status s = EnsureModelRecord(h.id, h.house_json, "active"); !s.ok()) return s;
    HouseFileResult parsed = ParseHouseJson(h.house_json);
    if (!parsed.ok()) {
      return Internal("stored house '" + h.id + "' no longer loads: " + parsed.problems[0].path +
                      ": " + parsed.problems[0].message);
    }
    auto runtime = OpenRuntime(parsed.house);
    if (!runtime.ok()) return runtime.status();
    WriterLock lock(houses_mutex_);
    houses_[h.id] = *runtime;
    house_json_[h.id] = h.house_json;
  }
  return Status::Ok();
}

Status Service::AddHouse(const HouseConfig& house, const std::string& house_json) {
  if (Find(house.id)) return Status::Ok();  // stored houses keep their stored file
  return CreateHouse(house, house_json);
}

Status Service::CreateHouse(const HouseConfig& house, const std::string& house_json) {
  MutexLock create(create_mutex_);
  if (Find(house.id)) return FailedPrecondition("house '" + house.id + "' exists");
  // Build the runtime before storing, so a house whose engine cannot be built is not stored.
  auto engine = factory_(house);
  if (!engine.ok()) return engine.status();
  if (Status s = store_->houses().CreateHouse({house.id, house_json, options_.now_s()}); !s.ok())
    return s;
  if (Status s = EnsureModelRecord(house.id, house_json, options_.new_house_mode); !s.ok()) {
    return s;
  }
  auto runtime = HouseRuntime::Open(house, std::move(engine).value(), store_.get(), &options_,
                                    &metrics_, &pool_);
  if (!runtime.ok()) return runtime.status();
  std::shared_ptr<HouseRuntime> shared(std::move(runtime).value());
  if (Status s = ApplyModel(shared.get()); !s.ok()) return s;
  {
    WriterLock lock(houses_mutex_);
    houses_[house.id] = shared;
    house_json_[house.id] = house_json;
  }
  LogInfo("house '" + house.id + "' created (" + std::to_string(house.rooms.size()) + " rooms, " +
          (shared->advisory() ? "shadow" : "active") + " mode)");
  return Status::Ok();
}

Status Service::ReplaceHouse(const HouseConfig& house, const std::string& house_json,
                             std::vector<std::string>* notes) {
  MutexLock create(create_mutex_);
  // A new house file is a new model version (origin "house_file"), active at once.
  int version_added = 0;
  bool rooms_kept = false;
  Status s = SwitchLocked(
      house, house_json,
      [&](int64_t house_time_s, bool same_rooms) {
        rooms_kept = same_rooms;
        db::ModelVersionRecord version;
        version.created_at_s = options_.now_s();
        version.origin = "house_file";
        version.description = "house file replaced (PUT or --replace-stored-houses)";
        version.house_json = house_json;
        version.reason = "a house file is taken as given";
        Status added = store_->houses().AddModelVersion(
            house.id, &version, true,
            {house_time_s, "house_replaced",
             same_rooms ? "house file replaced; same rooms: estimators carried over"
                        : "house file replaced; rooms changed: estimators restarted"});
        version_added = version.version;
        return added;
      },
      notes);
  if (s.ok()) {
    LogInfo("house '" + house.id + "': house file replaced, now model version " +
            std::to_string(version_added) +
            (rooms_kept ? " (same rooms: estimators carry on)"
                        : " (rooms changed: estimators restart)"));
  }
  return s;
}

Status Service::SwitchLocked(const HouseConfig& house, const std::string& house_json,
                             const std::function<Status(int64_t, bool)>& commit,
                             std::vector<std::string>* notes) {
  std::shared_ptr<HouseRuntime> old = Find(house.id);
  if (!old) return NotFound("no house '" + house.id + "'");
  auto engine = factory_(house);
  if (!engine.ok()) return engine.status();
  const HouseConfig& before = old->house();
  bool same_rooms = before.rooms.size() == house.rooms.size();
  for (size_t i = 0; same_rooms && i < house.rooms.size(); ++i) {
    same_rooms = before.rooms[i].id == house.rooms[i].id;
  }
  // Retire first: the old runtime's in-flight write completes and no later one lands in
  // memory that is about to be dropped.
  old->Retire();
  const auto snapshot = old->snapshot();
  const int64_t house_time_s = std::max(snapshot->last_step_s, snapshot->last_measurement_s);
  if (Status s = commit(house_time_s, same_rooms); !s.ok()) {
    old->Unretire();
    return s;
  }
  // The new runtime restores the loop state the old one committed last: the estimators
  // (room and floor temperatures, heat disturbances, covariance) and the hourly plan carry
  // on under the new model, so the next step starts where the last one ended.
  auto runtime = HouseRuntime::Open(house, std::move(engine).value(), store_.get(), &options_,
                                    &metrics_, &pool_);
  if (!runtime.ok()) return runtime.status();
  std::shared_ptr<HouseRuntime> shared(std::move(runtime).value());
  if (Status s = ApplyModel(shared.get()); !s.ok()) return s;
  notes->push_back(same_rooms ? "same rooms: the estimators carry on from their state"
                              : "the rooms changed: the estimators restart at the next sample");
  if (!same_rooms &&
      before.single_zone.floor_capacity_j_per_k == house.single_zone.floor_capacity_j_per_k &&
      before.single_zone.ambient_conductance_w_per_k ==
          house.single_zone.ambient_conductance_w_per_k) {
    notes->push_back(
        "the rooms changed but single_zone did not: check its parameters (the whole-house "
        "model the hourly plan uses)");
  }
  WriterLock lock(houses_mutex_);
  houses_[house.id] = shared;
  house_json_[house.id] = house_json;
  return Status::Ok();
}

Status Service::DeleteHouse(const std::string& id) {
  MutexLock create(create_mutex_);
  std::shared_ptr<HouseRuntime> old = Find(id);
  if (!old) return NotFound("no house '" + id + "'");
  old->Retire();
  if (Status s = store_->houses().DeleteHouse(id); !s.ok()) {
    old->Unretire();
    return s;
  }
  {
    WriterLock lock(houses_mutex_);
    houses_.erase(id);
    house_json_.erase(id);
  }
  LogInfo("house '" + id + "' deleted with everything stored for it");
  return Status::Ok();
}

std::shared_ptr<HouseRuntime> Service::Find(const std::string& id) const {
  ReaderLock lock(houses_mutex_);
  auto it = houses_.find(id);
  return it == houses_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<HouseRuntime>> Service::Houses() const {
  ReaderLock lock(houses_mutex_);
  std::vector<std::shared_ptr<HouseRuntime>> all;
  for (const auto& [id, runtime] : houses_) all.push_back(runtime);
  return all;
}

std::string Service::StoredHouseJson(const std::string& id) const {
  ReaderLock lock(houses_mutex_);
  auto it = house_json_.find(id);
  return it == house_json_.end() ? std::string() : it->second;
}

}  // namespace heatmpc::service
