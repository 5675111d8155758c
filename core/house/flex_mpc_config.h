#pragma once
// Settings of the flex MPC (thesis chapter 9), as read from the house file's "flex_mpc"
// section.

namespace heatmpc {

// What the upper layer plans on: the thesis's single-zone model of the mean room (chapter
// 9), or every room on the multi-zone model (core/control/room_plan_mpc.h,
// docs/per-room-plan.md). House file: "upper_layer": "auto" (the default), "single_zone" or
// "per_room". Auto is the per-room plan for a heat pump that cannot modulate its supply
// (actuation heat_pump "sg_ready" or "enable_relay": it runs on its own curve, so the
// comfort layer cannot lower the supply to share the mean room's heat out, and the
// single-zone plan's heat lands in the floors that take it most easily,
// docs/installation-profiles.md) and the single-zone plan otherwise (ResolvedUpperLayer).
enum class UpperLayer { kAuto, kSingleZone, kPerRoom };

// What the upper layer assumes for the hours past the published day-ahead prices (at most
// 12-36 h are published). House file "prices_beyond_published": "same_hour_yesterday" (the
// default: the last published day repeated) or "forecast" (core/forecast/price_forecaster.h:
// hour of week and recent level, fitted on DK2 winters, docs/prices.md).
enum class PriceBeyondPublished { kSameHourYesterday, kForecast };

struct FlexMpcConfig {
  // Control period of the upper layer, s (thesis: 3600 s).
  double sample_time_s = 3600.0;
  // Prediction horizon in steps (thesis: 24 h). Must work up to 96.
  int horizon_steps = 24;
  // Weight on the squared mean-room-temperature error, DKK per K^2 per step. The thesis
  // tuned Bryson's rule by 1.5e9 without stating units (docs/model-notes.md); we state the
  // cost in DKK so this weight reads as "DKK a 1 K error costs for one hour".
  double tracking_weight_dkk_per_k2 = 2.0;
  // Weight on the soft terminal constraint's slack, DKK per K^2.
  double terminal_slack_weight_dkk_per_k2 = 100.0;
  // What one compressor start costs, DKK (wear; not in the thesis): each off -> on switch of
  // a plan adds it to the objective, so the plan merges on-periods when shifting load earns
  // less than a start costs. 0: starts are free (the thesis).
  double start_cost_dkk = 0.0;
  // The room check (not in the thesis; docs/comfort-every-room.md): the plan is simulated
  // room by room on the multi-zone model, and where a room would fall below its reference -
  // comfort.band_cold_k + room_check_margin_k, the mean's reference of those hours is raised by
  // the shortfall and the plan made once more. false: the thesis's single-zone plan alone.
  bool room_check = true;
  double room_check_margin_k = 0.3;
  UpperLayer upper_layer = UpperLayer::kAuto;
  PriceBeyondPublished prices_beyond_published = PriceBeyondPublished::kSameHourYesterday;
  // The per-room plan's comfort costs, DKK per K and hour of each room's temperature at the
  // end of a step: below its reference (tracking), below reference - comfort.band_cold_k
  // (on top of the first: the cold bound people feel), above reference + band_warm_k.
  double room_below_reference_dkk_per_k_h = 0.5;
  double room_cold_dkk_per_k_h = 10.0;
  double room_warm_dkk_per_k_h = 0.5;
  // Wall-clock budget of one solve, ms; past it the best solution so far is returned.
  double time_budget_ms = 5000.0;
  // Branch and bound stops when no open node can beat the best plan by more than this, DKK.
  // 1e-4 DKK is far below anything a price or a weight resolves.
  double optimality_gap_dkk = 1e-4;
};

}  // namespace heatmpc
