#pragma once
// Core values to the API.md response bodies (C, UTC times with Z).

#include <nlohmann/json.hpp>

#include "api/house_runtime.h"

namespace heatmpc::api {

nlohmann::json SetpointsJson(const HouseSnapshot& snapshot, const HouseConfig& house);
nlohmann::json BudgetJson(const std::optional<BudgetPlan>& plan);
nlohmann::json StateJson(const HouseSnapshot& snapshot, const HouseConfig& house);
nlohmann::json ReferencesJson(const HouseSnapshot& snapshot, const HouseConfig& house);

}  // namespace heatmpc::api
