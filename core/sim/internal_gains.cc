#include "core/sim/internal_gains.h"

#include <algorithm>
#include <random>

#include "core/common/time.h"

namespace heatmpc {

InternalGains::InternalGains(const HouseConfig& house, const InternalGainOptions& options,
                             uint64_t seed, int64_t start_time_s, int days)
    : options_(options), start_time_s_(start_time_s) {
  const size_t n = house.rooms.size();
  ground_share_.assign(n, 0.0);
  first_share_.assign(n, 0.0);
  area_share_.assign(n, 0.0);
  double ground = 0.0, first = 0.0, total = 0.0, largest = -1.0;
  for (size_t i = 0; i < n; ++i) {
    const RoomConfig& r = house.rooms[i];
    total += r.floor_area_m2;
    (r.floor == 0 ? ground : first) += r.floor_area_m2;
    if (r.floor == 0 && r.floor_area_m2 > largest) {
      largest = r.floor_area_m2;
      kitchen_ = static_cast<int>(i);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const RoomConfig& r = house.rooms[i];
    area_share_[i] = total > 0 ? r.floor_area_m2 / total : 0.0;
    if (r.floor == 0 && ground > 0) ground_share_[i] = r.floor_area_m2 / ground;
    if (r.floor != 0 && first > 0) first_share_[i] = r.floor_area_m2 / first;
  }
  // A house with one storey sleeps where it lives.
  if (first <= 0.0) first_share_ = ground_share_;

  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int d = 0; d < days + 3; ++d) {
    const int64_t day_start = start_time_s + static_cast<int64_t>(d) * kSecondsPerDay;
    const int weekday = static_cast<int>(((day_start + 3600) / kSecondsPerDay + 3) % 7);
    const bool weekend = weekday >= 5;
    Day day;
    day.at_home_all_day = weekend;
    day.wake_h = weekend ? 8.0 + 0.75 * normal(rng) : 6.5 + 0.5 * normal(rng);
    day.leave_h = 8.0;
    day.return_h = 16.5 + 0.75 * normal(rng);
    day.bed_h = 22.75 + 0.5 * normal(rng);
    day.dinner_h = 17.75 + 0.5 * normal(rng);
    day.wake_h = std::clamp(day.wake_h, 5.0, 10.5);
    day.return_h = std::clamp(day.return_h, 14.0, 19.0);
    day.dinner_h = std::max(day.dinner_h, day.at_home_all_day ? 16.5 : day.return_h);
    days_.push_back(day);
  }
}

std::vector<double> InternalGains::GainsW(int64_t time_s) const {
  const size_t n = area_share_.size();
  std::vector<double> gains(n, 0.0);
  const int64_t local_s = time_s + 3600;  // CET
  const int64_t local_start = start_time_s_ + 3600;
  const int d = std::clamp(static_cast<int>((local_s - local_start) / kSecondsPerDay), 0,
                           static_cast<int>(days_.size()) - 1);
  const Day& day = days_[d];
  const double h =
      static_cast<double>(((local_s % kSecondsPerDay) + kSecondsPerDay) % kSecondsPerDay) / 3600.0;
  const double people = options_.occupants;
  const bool asleep = h < day.wake_h || h >= day.bed_h;
  const bool away = !day.at_home_all_day && h >= day.leave_h && h < day.return_h;
  for (size_t i = 0; i < n; ++i) gains[i] += options_.appliance_base_w * area_share_[i];
  if (asleep) {
    for (size_t i = 0; i < n; ++i)
      gains[i] += people * options_.asleep_gain_w_per_person * first_share_[i];
  } else if (!away) {
    for (size_t i = 0; i < n; ++i)
      gains[i] += people * options_.awake_gain_w_per_person * ground_share_[i];
  }
  if (h >= day.wake_h + 0.25 && h < day.wake_h + 0.5) gains[kitchen_] += options_.breakfast_gain_w;
  if (h >= day.dinner_h && h < day.dinner_h + 50.0 / 60.0)
    gains[kitchen_] += options_.dinner_gain_w;
  return gains;
}

}  // namespace heatmpc
