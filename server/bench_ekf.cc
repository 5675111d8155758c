// heatmpc bench ekf: how long one EKF step (measurement and time update, 22 states for the
// default house) and one KF step take. Inputs are a seeded random walk through realistic
// operating points, so the work per step matches the controller's.
#include <chrono>
#include <cstdio>
#include <random>

#include "core/common/units.h"
#include "core/estimation/multizone_ekf.h"
#include "core/estimation/single_zone_kf.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"

namespace heatmpc::cli {

namespace {

struct BenchEkfOptions {
  long long steps = 5000;
  long long seed = 1;
  std::string house;
  bool json = false;
};

int RunBenchEkf(const BenchEkfOptions& o) {
  const long long steps = o.steps, seed = o.seed;
  const bool json = o.json;
  const std::string house_path = o.house.empty() ? DefaultHouseFile() : o.house;
  HouseConfig house;
  if (!LoadHouseForCommand("bench ekf", house_path, &house)) return 1;
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(house);
  StatusOr<SingleZoneKf> kf = SingleZoneKf::Create(house);
  if (!ekf.ok() || !kf.ok()) {
    std::fprintf(stderr, "heatmpc bench ekf: %s\n",
                 (!ekf.ok() ? ekf.status() : kf.status()).message().c_str());
    return 1;
  }
  const MultiZoneModel& model = ekf->model();
  const int n = model.room_count();
  std::mt19937_64 rng(static_cast<uint64_t>(seed));
  std::normal_distribution<double> noise(0.0, 0.2);
  std::bernoulli_distribution valve(0.6);

  EstimatorState ekf_state = ekf->InitialState(0);
  EstimatorState kf_state = kf->InitialState(0);
  Eigen::VectorXd truth = Eigen::VectorXd::Constant(2 * n, KelvinFromCelsius(21.0));
  std::vector<double> ekf_us, kf_us;
  ekf_us.reserve(steps);
  kf_us.reserve(steps);
  const long long warmup = std::min<long long>(200, steps);
  using Clock = std::chrono::steady_clock;
  for (long long k = 0; k < steps + warmup; ++k) {
    std::vector<bool> open(n);
    for (int i = 0; i < n; ++i) open[i] = valve(rng);
    MultiZoneInput u{model.FlowsForValves(open), KelvinFromCelsius(30.0)};
    Disturbance d{0.1, KelvinFromCelsius(2.0)};
    truth = model.Step(truth, u, d);
    RoomTemperatureMeasurement y{truth.tail(n), std::vector<bool>(n, true)};
    for (int i = 0; i < n; ++i) y.temperature_k(i) += noise(rng);

    auto t0 = Clock::now();
    Status s1 = ekf->Correct(y, &ekf_state);
    Status s2 = ekf->Predict(u, d, &ekf_state);
    auto t1 = Clock::now();
    Status s3 = kf->Correct(model.MeanRoomTemperatureK(truth), &kf_state);
    Status s4 = kf->Predict(2000.0, d, &kf_state);
    auto t2 = Clock::now();
    if (!s1.ok() || !s2.ok() || !s3.ok() || !s4.ok()) {
      std::fprintf(stderr, "heatmpc bench ekf: filter step failed\n");
      return 1;
    }
    if (k >= warmup) {
      ekf_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      kf_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    }
  }
  const TimingSummary e = Summarise(ekf_us), f = Summarise(kf_us);
  if (json) {
    std::printf(
        "{\"ekf\": {\"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, \"states\": %d}, "
        "\"kf\": {\"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f}, \"steps\": %lld}\n",
        e.median, e.p99, e.max, 2 * n, f.median, f.p99, f.max, steps);
  } else {
    std::printf("EKF step (%d states): median %.1f us, p99 %.1f us, max %.1f us\n", 2 * n, e.median,
                e.p99, e.max);
    std::printf("KF step  (2 states):  median %.2f us, p99 %.2f us, max %.2f us\n", f.median, f.p99,
                f.max);
  }
  return 0;
}

}  // namespace

void AddBenchEkf(CLI::App* bench, CommandRun* run) {
  auto o = std::make_shared<BenchEkfOptions>();
  CLI::App* c = bench->add_subcommand(
      "ekf",
      "EKF (15 min, multi-zone) and KF (60 min, single-zone) step times: N steps of each "
      "after a warm-up, median and p99 in microseconds");
  c->add_option("--steps", o->steps, "steps of each filter")
      ->check(CLI::Range(1LL, 10000000LL))
      ->capture_default_str();
  c->add_option("--seed", o->seed, "random measurements")->capture_default_str();
  c->add_option("--house", o->house, "house file (default the thesis house)")
      ->check(ReadableFile("house file"));
  c->add_flag("--json", o->json, "JSON output");
  c->callback([o, run] { *run = [o] { return RunBenchEkf(*o); }; });
}

}  // namespace heatmpc::cli
