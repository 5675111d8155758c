#pragma once
// Heat from occupants, cooking and appliances: a disturbance the plant has and no
// controller model knows about (the thesis's models have none). Deterministic per seed:
// each day draws its own wake-up, leave, return and dinner times.
//
// Schedule (UTC+1 local time): occupants sleep in the first-floor rooms until wake-up
// (weekdays 06:30 +- 30 min, weekends 08:00 +- 45 min), are on the ground floor until
// leaving at 08:00 on weekdays, return at 16:30 +- 45 min (weekends at home all day) and go
// to bed at 22:45 +- 30 min. Cooking: breakfast 15 min after wake-up and dinner around
// 17:45 (+- 30 min) for 50 min, in the largest ground-floor room (taken as the kitchen /
// living room). Appliances: a constant base load spread over all rooms by floor area.
//
// Thread-safety: immutable after construction.

#include <cstdint>
#include <vector>

#include "core/house/house.h"

namespace heatmpc {

struct InternalGainOptions {
  int occupants = 3;
  double awake_gain_w_per_person = 80.0;  // sensible heat, sedentary (ISO 7730 ~1.2 met)
  double asleep_gain_w_per_person = 60.0;
  double breakfast_gain_w = 400.0;  // sensible share of cooking
  double dinner_gain_w = 900.0;
  double appliance_base_w = 120.0;  // fridge, standby, lighting, averaged
};

class InternalGains {
 public:
  InternalGains(const HouseConfig& house, const InternalGainOptions& options, uint64_t seed,
                int64_t start_time_s, int days);
  // Gains per room (house order) at time_s, W.
  std::vector<double> GainsW(int64_t time_s) const;

 private:
  struct Day {
    double wake_h, leave_h, return_h, bed_h, dinner_h;
    bool at_home_all_day;
  };
  InternalGainOptions options_;
  int64_t start_time_s_;
  std::vector<Day> days_;
  std::vector<double> ground_share_, first_share_, area_share_;
  int kitchen_ = 0;
};

}  // namespace heatmpc
