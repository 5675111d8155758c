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
      slot_s_(std::max<int64_t>(1, slot_s)) {
  const int cycles = std::clamp(options.cycles, 1, std::max(1, slots()));
  const uint64_t seed = Fnv1a(house_id) ^ (static_cast<uint64_t>(start_s_) * 0x9E3779B97F4A7C15ull);
  for (int c = 0; c < cycles; ++c) {
    std::mt19937_64 draw(seed + static_cast<uint64_t>(c));
    std::vector<int> order(rooms_);
    std::iota(order.begin(), order.end(), 0);
    // Fisher-Yates, as Table 2.1's orders were drawn: every order equally likely.
    for (int i = rooms_ - 1; i > 0; --i) {
      std::swap(order[i], order[draw() % static_cast<uint64_t>(i + 1)]);
    }
    std::vector<int> rank(rooms_);
    for (int k = 0; k < rooms_; ++k) rank[order[k]] = k;
    orders_.push_back(std::move(order));
    rank_.push_back(std::move(rank));
  }
}

int ExcitationSchedule::SlotIndex(int64_t time_s) const {
  return static_cast<int>((FloorToMultiple(time_s, slot_s_) - start_s_) / slot_s_);
}

bool ExcitationSchedule::Active(int64_t time_s) const {
  const int j = SlotIndex(time_s);
  return j >= 0 && j < slots();
}

int ExcitationSchedule::SwitchSlot(int cycle, int room, bool open) const {
  // Cycle c covers slots [first, next); its switches are spaced evenly over it, in steps of
  // 1/(2n): the n openings from its start, the n closings (same order) one step after the
  // half, so the last room closes as the next cycle's first opens. Some valve is thus open
  // all day and the heat pump need not stop: its minimum off-time would hold the next
  // cycle back for hours.
  const int first = cycle * slots() / cycles();
  const int length = (cycle + 1) * slots() / cycles() - first;
  const int event = rank_[cycle][room] + (open ? 0 : rooms_ + 1);
  return first + static_cast<int>(static_cast<int64_t>(event) * length / (2 * rooms_));
}

std::vector<bool> ExcitationSchedule::ValvesOpen(int64_t time_s) const {
  std::vector<bool> open(rooms_, false);
  if (!Active(time_s) || rooms_ == 0) return open;
  const int j = SlotIndex(time_s);
  int cycle = cycles() - 1;
  while (cycle > 0 && j < cycle * slots() / cycles()) --cycle;
  for (int r = 0; r < rooms_; ++r) {
    open[r] = j >= SwitchSlot(cycle, r, true) && j < SwitchSlot(cycle, r, false);
  }
  return open;
}

ExcitationGuardResult ExcitationComfortGuard(const std::vector<bool>& scheduled,
                                             const std::vector<double>& temperature_k,
                                             const std::vector<double>& references_k, double band_k,
                                             double margin_k) {
  ExcitationGuardResult out;
  out.valves_open = scheduled;
  const double margin = std::clamp(margin_k, 0.0, std::max(0.0, band_k));
  const size_t n = std::min({scheduled.size(), temperature_k.size(), references_k.size()});
  for (size_t i = 0; i < n; ++i) {
    const double deviation_k = temperature_k[i] - references_k[i];
    if (deviation_k <= -band_k + margin) {
      if (!scheduled[i]) out.forced_open.push_back(static_cast<int>(i));
      out.valves_open[i] = true;
    } else if (deviation_k >= band_k - margin) {
      if (scheduled[i]) out.forced_closed.push_back(static_cast<int>(i));
      out.valves_open[i] = false;
    }
  }
  return out;
}

}  // namespace heatmpc
