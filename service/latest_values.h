#pragma once
// The newest value of every measured field, each with its own time: home automation posts
// one sensor per change, so a control step must see the outdoor temperature posted at
// 05:14, the rooms posted at 05:12 and the electric power posted at 05:15 together, not
// only the sample that happened to open the slot. A field counts for a step while it is at
// most max_age_s old; older ones are left out and named.
//
// Thread-safety: none; the owning HouseRuntime guards it with its write mutex.

#include <cstdint>
#include <string>
#include <vector>

#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc::service {

class LatestValues {
 public:
  explicit LatestValues(const HouseConfig& house);

  // Takes every field the sample carries whose time is not older than what is held.
  void Add(const Measurement& sample);
  // Clears everything (a rewound clock).
  void Clear();

  // The fields known at time_s that are at most max_age_s old, as one sample with time_s;
  // *left_out names every field seen before but older than that ("room 0.3 (last
  // 2021-01-04T05:02:00Z)"), and rooms never seen ("room 1.2 (no value yet)").
  Measurement At(int64_t time_s, double max_age_s, std::vector<std::string>* left_out) const;
  // Time of the newest value of any field, 0 when none.
  int64_t newest_s() const { return newest_s_; }
  // Time of the newest room temperature, 0 when none.
  int64_t newest_room_s() const;

 private:
  template <typename T>
  struct Field {
    std::optional<T> value;
    int64_t time_s = 0;
  };
  const HouseConfig* house_;  // a pointer, so a copy can be assigned back (a rollback)
  std::vector<Field<double>> rooms_;
  std::vector<Field<bool>> valves_;
  Field<double> outdoor_, irradiance_, supply_, return_, electric_, pv_;
  int64_t newest_s_ = 0;
};

}  // namespace heatmpc::service
