#include "core/control/excitation_schedule.h"

#include <algorithm>
#include <numeric>
#include <random>

#include "core/common/time.h"

namespace heatmpc {
namespace {

// FNV-1a, 64 bit: a stable hash of the house id (std::hash is not fixed by the standard).
uint64_t Fnv1a(const std::string& text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

ExcitationSchedule::ExcitationSchedule(const std::string& house_id, int rooms, int64_t start_s,
                                       int64_t slot_s, ExcitationScheduleOptions options)
    : rooms_(std::max(0, rooms)),
      start_s_(FloorToMultiple(start_s, std::max<int64_t>(1, slot_s))),
      slot_s_(std::max<int64_t>(1, slot_s)),
      cycles_(std::clamp(options.cycles, 1, std::max(1, slots() / 2))) {
  std::mt19937_64 draw(Fnv1a(house_id) ^ (static_cast<uint64_t>(start_s_) * 0x9E3779B97F4A7C15ull));
  order_.resize(rooms_);
  std::iota(order_.begin(), order_.end(), 0);
  // Fisher-Yates, as Table 2.1's orders were drawn: every order equally likely.
  for (int i = rooms_ - 1; i > 0; --i) {
    std::swap(order_[i], order_[draw() % static_cast<uint64_t>(i + 1)]);
  }
  rank_.resize(rooms_);
  for (int k = 0; k < rooms_; ++k) rank_[order_[k]] = k;
}

int ExcitationSchedule::SlotIndex(int64_t time_s) const {
  return static_cast<int>((FloorToMultiple(time_s, slot_s_) - start_s_) / slot_s_);
}

bool ExcitationSchedule::Active(int64_t time_s) const {
  const int j = SlotIndex(time_s);
  return j >= 0 && j < slots();
}

int ExcitationSchedule::SwitchSlot(int cycle, int room, bool open) const {
  // Room k of the order lags the first by k/n of a period; open for the first half of it.
  const int period = period_slots();
  const int phase = static_cast<int>(static_cast<int64_t>(rank_[room]) * period / rooms_);
  return cycle * period + phase + (open ? 0 : period / 2);
}

std::vector<bool> ExcitationSchedule::ValvesOpen(int64_t time_s) const {
  std::vector<bool> open(rooms_, false);
  if (!Active(time_s) || rooms_ == 0) return open;
  const int j = SlotIndex(time_s);
  const int period = period_slots();
  for (int r = 0; r < rooms_; ++r) {
    const int since_open = ((j - SwitchSlot(0, r, true)) % period + period) % period;
    open[r] = since_open < period / 2;
  }
  return open;
}

ExcitationGuardResult ExcitationComfortGuard(const std::vector<bool>& scheduled,
                                             const std::vector<double>& temperature_k,
                                             const std::vector<double>& references_k,
                                             double band_cold_k, double band_warm_k,
                                             double margin_share) {
  ExcitationGuardResult out;
  out.valves_open = scheduled;
  const double share = std::clamp(margin_share, 0.0, 1.0);
  const double cold_k = std::max(0.0, band_cold_k), warm_k = std::max(0.0, band_warm_k);
  const size_t n = std::min({scheduled.size(), temperature_k.size(), references_k.size()});
  for (size_t i = 0; i < n; ++i) {
    const double deviation_k = temperature_k[i] - references_k[i];
    if (deviation_k <= -cold_k * (1.0 - share)) {
      if (!scheduled[i]) out.forced_open.push_back(static_cast<int>(i));
      out.valves_open[i] = true;
    } else if (deviation_k >= warm_k * (1.0 - share)) {
      if (scheduled[i]) out.forced_closed.push_back(static_cast<int>(i));
      out.valves_open[i] = false;
    }
  }
  return out;
}

}  // namespace heatmpc
