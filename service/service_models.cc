// Model versions, fit jobs, the nightly fit and shadow mode (docs/identification.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/common/time.h"
#include "core/control/excitation_schedule.h"
#include "core/io/house_file.h"
#include "service/identification_data.h"
#include "service/model_report.h"
#include "service/service.h"

namespace heatmpc::service {
namespace {

int64_t HouseTimeS(const HouseRuntime& house) {
  const auto s = house.snapshot();
  return std::max(s->last_step_s, s->last_measurement_s);
}

Status UnknownHouse(const std::string& id) { return NotFound("no house '" + id + "'"); }

}  // namespace

Status Service::EnsureModelRecord(const std::string& id, const std::string& house_json,
                                  const std::string& mode) {
  auto model = store_->houses().HouseModel(id);
  if (!model.ok()) return model.status();
  if (model->active_version > 0) return Status::Ok();
  const int64_t now_s = options_.now_s();
  if (model->updated_at_s == 0) {
    if (Status s = store_->houses().SetHouseMode(
            id, mode, now_s, {now_s, "mode_set", "house starts in " + mode + " mode"});
        !s.ok()) {
      return s;
    }
  }
  db::ModelVersionRecord version;
  version.created_at_s = now_s;
  version.origin = "house_file";
  version.description = "the house file the house was created with";
  version.house_json = house_json;
  version.reason = "a house file is taken as given";
  return store_->houses().AddModelVersion(
      id, &version, true, {now_s, "model_version_added", "version 1: the house file"});
}

Status Service::ApplyModel(HouseRuntime* runtime) {
  auto model = store_->houses().HouseModel(runtime->house().id);
  if (!model.ok()) return model.status();
  runtime->SetAdvisory(model->mode == "shadow");
  runtime->SetModelVersion(model->active_version);
  return Status::Ok();
}

StatusOr<std::vector<db::ModelVersionRecord>> Service::ModelVersions(const std::string& id) const {
  if (!Find(id)) return UnknownHouse(id);
  return store_->houses().ModelVersions(id, false);
}

StatusOr<db::ModelVersionRecord> Service::ModelVersion(const std::string& id, int version) const {
  if (!Find(id)) return UnknownHouse(id);
  auto v = store_->houses().ModelVersion(id, version);
  if (!v.ok()) return v.status();
  if (!*v) {
    return NotFound("house '" + id + "' has no model version " + std::to_string(version))
        .WithField("/version");
  }
  return **v;
}

StatusOr<db::HouseModelRecord> Service::HouseModel(const std::string& id) const {
  if (!Find(id)) return UnknownHouse(id);
  return store_->houses().HouseModel(id);
}

Status Service::ActivateModelVersion(const std::string& id, int version,
                                     std::vector<std::string>* notes) {
  MutexLock create(create_mutex_);
  std::shared_ptr<HouseRuntime> current = Find(id);
  if (!current) return UnknownHouse(id);
  auto stored = store_->houses().ModelVersion(id, version);
  if (!stored.ok()) return stored.status();
  if (!*stored) {
    return InvalidArgument("house '" + id + "' has no model version " + std::to_string(version))
        .WithReason("unknown_version")
        .WithField("/version");
  }
  if (current->model_version() == version) {
    notes->push_back("version " + std::to_string(version) + " is already active: nothing changed");
    return Status::Ok();
  }
  HouseFileResult parsed = ParseHouseJson((*stored)->house_json);
  if (!parsed.ok()) {
    return Internal("model version " + std::to_string(version) + " no longer loads: " +
                    parsed.problems[0].path + ": " + parsed.problems[0].message);
  }
  if (!(*stored)->accepted) {
    notes->push_back("this version failed validation (" + (*stored)->reason +
                     "); activated because it was asked for");
  }
  const int from_version = current->model_version();
  Status switched = SwitchLocked(
      parsed.house, (*stored)->house_json,
      [&](int64_t house_time_s, bool) {
        return store_->houses().ActivateModelVersion(
            id, version,
            {house_time_s, "model_activated",
             "model version " + std::to_string(version) + " (" + (*stored)->origin +
                 ") activated, replacing version " + std::to_string(from_version) + " at " +
                 FormatTime(options_.now_s())});
      },
      notes);
  if (switched.ok()) {
    LogInfo("house '" + id + "': model version " + std::to_string(version) + " (" +
            (*stored)->origin + (((*stored)->accepted) ? "" : ", failed validation") +
            ") activated, replacing version " + std::to_string(from_version));
  }
  return switched;
}

Status Service::SetMode(const std::string& id, const std::string& mode) {
  std::shared_ptr<HouseRuntime> house = Find(id);
  if (!house) return UnknownHouse(id);
  if (mode != "shadow" && mode != "active") {
    return InvalidArgument("'" + mode + "' is not a mode: use shadow or active")
        .WithReason("invalid")
        .WithField("/mode");
  }
  const int64_t house_time_s = HouseTimeS(*house);
  const std::string before = house->advisory() ? "shadow" : "active";
  if (Status s = store_->houses().SetHouseMode(id, mode, options_.now_s(),
                                               {house_time_s, "mode_set", "mode set to " + mode});
      !s.ok()) {
    return Internal("could not store: " + s.message()).WithReason("storage_error");
  }
  house->SetAdvisory(mode == "shadow");
  LogInfo("house '" + id + "': mode " +
          (before == mode ? mode + " (unchanged)" : before + " -> " + mode));
  return Status::Ok();
}

StatusOr<IdentificationData> Service::FitData(const HouseRuntime& house, int64_t from_s,
                                              int64_t to_s, IdentificationOptions* options) const {
  options->holdout_s = options_.identify_holdout_days * 86400.0;
  options->max_iterations = options_.identify_max_iterations;
  options->max_wall_s = options_.identify_time_budget_s;
  const int64_t newest_s = house.snapshot()->last_measurement_s;
  if (to_s <= from_s) {
    return InvalidArgument("must be after from (" + FormatTime(from_s) + ")").WithField("/to");
  }
  if (newest_s == 0) {
    return InvalidArgument("the house has no stored samples yet").WithField("/from");
  }
  if (to_s > newest_s + 900) {
    return InvalidArgument("the window ends at " + FormatTime(to_s) +
                           ", after the house's newest sample (" + FormatTime(newest_s) +
                           "): a window in the future has no data")
        .WithReason("window_in_future")
        .WithField("/to");
  }
  const double min_s = options->min_fit_s + options->holdout_s;
  if (static_cast<double>(to_s - from_s) < min_s) {
    return InvalidArgument(
               "the window is " + std::to_string((to_s - from_s) / 3600) +
               " h long; a fit needs at least " + std::to_string(static_cast<int>(min_s / 3600)) +
               " h (" + std::to_string(static_cast<int>(options->min_fit_s / 86400)) +
               " days to fit and " + std::to_string(static_cast<int>(options->holdout_s / 86400)) +
               " held out for validation)")
        .WithReason("window_too_short")
        .WithField("/from");
  }
  // A window reaching back before the house's first sample fails on its first slot; say
  // that (how much history there is, how much a fit needs) rather than report a gap.
  auto span = store_->samples().SeriesTimeSpan(house.house().id);
  if (!span.ok()) return span.status();
  const int64_t first_slot_s = (from_s + 899) / 900 * 900;
  if (*span && (*span)->first > first_slot_s + 900) {
    const int64_t first_s = (*span)->first;
    const std::string held = "the house has " + std::to_string((newest_s - first_s) / 3600) +
                             " h of samples (" + FormatTime(first_s) + " .. " +
                             FormatTime(newest_s) + ")";
    if (static_cast<double>(newest_s - first_s) < min_s) {
      return InvalidArgument(
                 held + "; a fit needs at least " + std::to_string(static_cast<int>(min_s / 3600)) +
                 " h (" + std::to_string(static_cast<int>(options->min_fit_s / 86400)) +
                 " days to fit and " +
                 std::to_string(static_cast<int>(options->holdout_s / 86400)) +
                 " held out for validation), and the window starts at " + FormatTime(from_s) +
                 ", before the first sample: wait for more data or post older history")
          .WithReason("history_too_short")
          .WithField("/from");
    }
    return InvalidArgument(held + "; the window starts at " + FormatTime(from_s) +
                           ", before the first sample: choose from at or after " +
                           FormatTime(first_s))
        .WithReason("window_before_history")
        .WithField("/from");
  }
  const double max_age_s = house.house().operation.measurement_max_age_s;
  auto samples = house.StoredSamples(from_s - static_cast<int64_t>(max_age_s), to_s + 900);
  if (!samples.ok()) return samples.status();
  auto data = BuildIdentificationData(house.house(), *samples, from_s, to_s, max_age_s);
  if (!data.ok()) return data.status();
  if (Status s = CheckIdentificationData(house.house(), *data, *options); !s.ok()) {
    return InvalidArgument(s.message()).WithReason("data_not_enough").WithField("/from");
  }
  return data;
}

StatusOr<db::FitJobRecord> Service::StartFit(const std::string& id, int64_t from_s, int64_t to_s,
                                             const std::string& requested_by,
                                             double time_budget_s) {
  std::shared_ptr<HouseRuntime> house = Find(id);
  if (!house) return UnknownHouse(id);
  const double server_budget_s = options_.identify_time_budget_s;
  if (!(std::isfinite(time_budget_s) && time_budget_s >= 0.0) ||
      (server_budget_s > 0.0 && time_budget_s > server_budget_s)) {
    char limit[64];
    std::snprintf(limit, sizeof(limit), "%g", server_budget_s);
    return InvalidArgument(server_budget_s > 0.0
                               ? "must be a number of seconds > 0 and at most the server's " +
                                     std::string(limit) + " s (--identify-time-budget-s)"
                               : std::string("must be a number of seconds > 0"))
        .WithReason("invalid")
        .WithField("/time_budget_s");
  }
  if (fit_jobs_->Active(id)) {
    return FailedPrecondition("house '" + id +
                              "' has a fit queued or running: wait for it or cancel it")
        .WithReason("fit_in_progress");
  }
  IdentificationOptions options;
  if (auto data = FitData(*house, from_s, to_s, &options); !data.ok()) return data.status();
  db::FitJobRecord job;
  job.house_id = id;
  job.state = "queued";
  job.requested_by = requested_by;
  job.from_s = from_s;
  job.to_s = to_s;
  job.created_at_s = options_.now_s();
  job.time_budget_s = time_budget_s;
  if (Status s = store_->houses().AddFitJob(&job); !s.ok()) {
    return Internal("could not store: " + s.message()).WithReason("storage_error");
  }
  fit_jobs_->Enqueue(job);
  LogInfo("house '" + id + "': fit job " + std::to_string(job.id) + " queued (" +
          FormatTime(from_s) + " .. " + FormatTime(to_s) + ", requested by " + requested_by + ")");
  return job;
}

StatusOr<db::FitJobRecord> Service::FitJob(const std::string& id, int64_t job) const {
  if (!Find(id)) return UnknownHouse(id);
  auto stored = store_->houses().FitJob(id, job);
  if (!stored.ok()) return stored.status();
  if (!*stored) return NotFound("house '" + id + "' has no fit job " + std::to_string(job));
  return **stored;
}

StatusOr<std::vector<db::FitJobRecord>> Service::FitJobs(const std::string& id) const {
  if (!Find(id)) return UnknownHouse(id);
  return store_->houses().FitJobs(id, 100);
}

StatusOr<db::FitJobRecord> Service::CancelFit(const std::string& id, int64_t job) {
  auto stored = FitJob(id, job);
  if (!stored.ok()) return stored.status();
  switch (fit_jobs_->Cancel(job)) {
    case FitJobs::Cancelled::kFromQueue:
      stored->state = "cancelled";
      stored->finished_at_s = options_.now_s();
      stored->reason = "cancelled before it ran; nothing changed";
      if (Status s = store_->houses().UpdateFitJob(*stored); !s.ok()) return s;
      return *stored;
    case FitJobs::Cancelled::kWhileRunning: {
      // Identify checks the flag every few simulations: the job ends within milliseconds
      // (longer only for a stand-in identify that ignores it).
      fit_jobs_->WaitNotRunning(job, std::chrono::seconds(5));
      auto ended = FitJob(id, job);
      if (ended.ok() && ended->state != "running" && ended->state != "queued") return *ended;
      stored->reason = "cancel requested: the running fit stops and stores nothing";
      return *stored;
    }
    case FitJobs::Cancelled::kNotActive:
      break;
  }
  return FailedPrecondition("fit job " + std::to_string(job) + " already ended (" + stored->state +
                            ")")
      .WithReason("job_finished");
}

void Service::WaitForFits() { fit_jobs_->WaitIdle(); }

Status Service::RequestExcitationDay(const std::string& id, int64_t start_s) {
  std::shared_ptr<HouseRuntime> house = Find(id);
  if (!house) return UnknownHouse(id);
  return house->RequestExcitation(start_s);
}

Status Service::CancelExcitationDay(const std::string& id) {
  std::shared_ptr<HouseRuntime> house = Find(id);
  if (!house) return UnknownHouse(id);
  return house->CancelExcitation();
}

StatusOr<Service::ExcitationDayStatus> Service::ExcitationDay(const std::string& id) const {
  std::shared_ptr<HouseRuntime> house = Find(id);
  if (!house) return UnknownHouse(id);
  const std::shared_ptr<const HouseSnapshot> snap = house->snapshot();
  ExcitationDayStatus out;
  if (!snap->excitation_start_s) return out;
  const HouseConfig& config = house->house();
  const int rooms = static_cast<int>(config.rooms.size());
  const int64_t slot_s = std::llround(config.comfort_mpc.sample_time_s);
  const ExcitationSchedule day(config.id, rooms, *snap->excitation_start_s, slot_s);
  out.requested_start_s = snap->excitation_start_s;
  out.start_s = day.start_s();
  out.end_s = day.end_s();
  out.slots = day.slots();
  out.slot_s = static_cast<int>(slot_s);
  for (int r : day.OpeningOrder()) out.opening_order.push_back(config.rooms[r].id);
  const bool stepped = snap->last_step_s != 0;
  if (stepped && day.Active(snap->last_step_s)) {
    out.state = "acting";
    out.slots_done = day.SlotIndex(snap->last_step_s) + 1;
    const std::vector<bool> open = day.ValvesOpen(snap->last_step_s);
    for (int r = 0; r < rooms; ++r) {
      if (open[r]) out.scheduled_open.push_back(config.rooms[r].id);
    }
  } else if (stepped && snap->last_step_s >= day.end_s()) {
    out.state = "finished";
    out.slots_done = out.slots;
  } else {
    out.state = "scheduled";
  }
  return out;
}

void Service::RunFitJob(db::FitJobRecord job, const std::atomic<bool>& cancelled) {
  auto finish = [&](const std::string& state, const std::string& reason) {
    job.state = state;
    job.reason = reason;
    job.finished_at_s = options_.now_s();
    if (Status s = store_->houses().UpdateFitJob(job); !s.ok() && options_.log_error) {
      options_.log_error("fit job " + std::to_string(job.id) + ": " + s.message());
    }
    LogInfo("house '" + job.house_id + "': fit job " + std::to_string(job.id) + " " + state +
            (job.version > 0 ? " (model version " + std::to_string(job.version) + ")" : "") + ": " +
            reason);
  };
  job.state = "running";
  job.started_at_s = options_.now_s();
  if (Status s = store_->houses().UpdateFitJob(job); !s.ok()) return finish("failed", s.message());
  LogInfo("house '" + job.house_id + "': fit job " + std::to_string(job.id) + " started (" +
          FormatTime(job.from_s) + " .. " + FormatTime(job.to_s) + ")");
  std::shared_ptr<HouseRuntime> house = Find(job.house_id);
  if (!house) return finish("failed", "the house was deleted");
  IdentificationOptions options;
  auto data = FitData(*house, job.from_s, job.to_s, &options);
  if (!data.ok()) return finish("failed", data.status().message());
  if (job.time_budget_s > 0.0) options.max_wall_s = job.time_budget_s;
  // DELETE of the job, or the server stopping (FitJobs' destructor), stops the fit.
  options.should_stop = [&cancelled] { return cancelled.load(); };
  // The prior is the house's active model: a fit refines what runs.
  const HouseConfig prior = house->house();
  StatusOr<IdentificationResult> result = options_.identify
                                              ? options_.identify(prior, *data, options)
                                              : Identify(prior, *data, options);
  if (cancelled) {
    bool server_stopping = false;
    {
      MutexLock lock(nightly_mutex_);
      server_stopping = stopping_;
    }
    // As the next start would mark it (a job does not outlive the process).
    if (server_stopping) {
      return finish("failed",
                    "interrupted: the server stopped before the fit finished; nothing changed");
    }
    return finish("cancelled", "cancelled while running; nothing was stored");
  }
  if (!result.ok()) return finish("failed", result.status().message());
  db::ModelVersionRecord version;
  version.created_at_s = options_.now_s();
  version.origin = "fit";
  version.description = "fit of " + FormatTime(job.from_s) + " .. " + FormatTime(job.to_s) +
                        " (held out from " + FormatTime(result->holdout_start_s) + ")";
  version.window_from_s = job.from_s;
  version.window_to_s = job.to_s;
  version.house_json = HouseToJson(result->house);
  version.report_json = IdentificationReportJson(*result, nullptr).dump();
  version.accepted = result->accepted;
  version.reason = result->reason;
  version.fit_job = job.id;
  const std::string verdict = result->accepted ? "accepted" : "rejected";
  // Core's reason starts with the verdict; a stand-in's may not.
  const std::string said =
      result->reason.rfind(verdict, 0) == 0 ? result->reason : verdict + ": " + result->reason;
  if (Status s =
          store_->houses().AddModelVersion(job.house_id, &version, false,
                                           {HouseTimeS(*house), "model_version_added",
                                            "fit job " + std::to_string(job.id) + ": " + said});
      !s.ok()) {
    return finish("failed", "could not store the version: " + s.message());
  }
  job.version = version.version;
  std::string reason = said;
  if (result->accepted && options_.adopt_accepted_fits) {
    std::vector<std::string> notes;
    Status s = ActivateModelVersion(job.house_id, version.version, &notes);
    if (s.ok()) {
      reason += "; adopted as the active version";
      auto model = store_->houses().HouseModel(job.house_id);
      if (model.ok() && model->mode == "shadow" && SetMode(job.house_id, "active").ok()) {
        reason += "; the house switched from shadow to active";
      }
    } else {
      reason += "; not adopted: " + s.message();
    }
  }
  finish("done", reason);
}

std::vector<std::string> Service::RunNightlyFits() {
  std::vector<std::string> lines;
  for (const auto& house : Houses()) {
    const std::string& id = house->house().id;
    const int64_t to_s = house->snapshot()->last_measurement_s / 900 * 900;
    const int64_t from_s = to_s - static_cast<int64_t>(options_.identify_days) * 86400;
    auto jobs = store_->houses().FitJobs(id, 1);
    if (jobs.ok() && !jobs->empty() && jobs->front().to_s >= to_s) {
      lines.push_back(id + ": skipped, no new samples since the last fit");
      continue;
    }
    auto job = StartFit(id, from_s, to_s, "nightly");
    lines.push_back(id + (job.ok() ? ": fit job " + std::to_string(job->id) + " queued"
                                   : ": skipped, " + job.status().message()));
  }
  return lines;
}

void Service::NightlyLoop() {
  // A start after today's time waits for tomorrow's (a restart does not rerun the night).
  const int64_t start_s = options_.now_s();
  int64_t last_day =
      start_s / 86400 - ((start_s % 86400) / 60 >= options_.identify_at_minute ? 0 : 1);
  MutexLock lock(nightly_mutex_);
  while (!stopping_) {
    const int64_t now_s = options_.now_s();
    const int64_t day = now_s / 86400;
    if (day != last_day && (now_s % 86400) / 60 >= options_.identify_at_minute) {
      last_day = day;
      lock.Unlock();
      for (const std::string& line : RunNightlyFits()) {
        if (options_.log_info) options_.log_info("nightly fit: " + line);
      }
      lock.Lock();
      continue;
    }
    lock.WaitUntil(nightly_wake_, std::chrono::steady_clock::now() + std::chrono::seconds(30));
  }
}

}  // namespace heatmpc::service
