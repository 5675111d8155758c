#include "core/reference/comfort_instances.h"

#include <cmath>
#include <random>
#include <set>
#include <string>

#include "core/common/units.h"

namespace heatmpc {
namespace {

// Log-uniform draw: the thesis's parameters span orders of magnitude.
double LogUniform(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  return std::exp(u(rng));
}

}  // namespace

ComfortMpcInputs MakeRandomComfortInputs(const ComfortMpc& mpc, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int n = mpc.model().room_count(), hp = mpc.horizon_steps();
  ComfortMpcInputs in;
  in.state_k.resize(2 * n);
  in.room_reference_k.resize(n);
  for (int i = 0; i < n; ++i) {
    const double floor_c = 20.0 + 7.0 * u01(rng);
    in.state_k(i) = KelvinFromCelsius(floor_c);
    in.state_k(n + i) = KelvinFromCelsius(floor_c - 2.0 * u01(rng));
    in.room_reference_k(i) = KelvinFromCelsius(19.0 + 4.0 * u01(rng));
  }
  const double ambient_c = -10.0 + 18.0 * u01(rng);
  const double solar = 0.5 * u01(rng);
  in.heat_budget_w.resize(hp);
  for (int l = 0; l < hp; ++l) {
    in.forecast.push_back(Disturbance{std::max(0.0, solar + 0.1 * (u01(rng) - 0.5)),
                                      KelvinFromCelsius(ambient_c + (u01(rng) - 0.5))});
    in.heat_budget_w(l) = 4000.0 * u01(rng);
  }
  return in;
}

HouseConfig MakeRandomRcHouse(const HouseConfig& base, int rooms, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  HouseConfig h = base;
  h.id = "random-" + std::to_string(rooms) + "-" + std::to_string(seed);
  h.rooms.clear();
  h.inner_walls.clear();
  for (int i = 0; i < rooms; ++i) {
    RoomConfig r;
    r.id = std::to_string(i / 8) + "." + std::to_string(i % 8 + 1);
    r.name = "Random room " + r.id;
    r.floor = i / 8;
    r.floor_area_m2 = 5.0 + 40.0 * u01(rng);
    r.nominal_flow_kg_per_s = LogUniform(rng, 0.0108, 0.0906);
    r.floor_capacity_j_per_k = LogUniform(rng, 2.48e6, 5.01e7);
    r.air_capacity_j_per_k = LogUniform(rng, 1.0e4, 1.0e5);
    r.solar_gain_w = LogUniform(rng, 60.0, 1500.0);
    r.floor_conductance_w_per_k = LogUniform(rng, 24.0, 2400.0);
    r.ambient_conductance_w_per_k = LogUniform(rng, 0.6, 54.0);
    r.floor_bias = 0.459 + (0.94 - 0.459) * u01(rng);
    r.return_factor = 0.978 + (1.018 - 0.978) * u01(rng);
    h.rooms.push_back(r);
  }
  std::set<std::pair<int, int>> joined;
  auto add_wall = [&](int a, int b) {
    if (a == b || !joined.insert({std::min(a, b), std::max(a, b)}).second) return;
    h.inner_walls.push_back({static_cast<int>(h.inner_walls.size()) + 1, h.rooms[a].id,
                             h.rooms[b].id, LogUniform(rng, 5.0, 60.0)});
  };
  for (int i = 1; i < rooms; ++i) add_wall(i - 1, i);
  std::uniform_int_distribution<int> pick(0, rooms - 1);
  for (int extra = 0; extra < rooms; ++extra) add_wall(pick(rng), pick(rng));
  return h;
}

}  // namespace heatmpc
