#pragma once
// The EKF that validation and the return-factor fit run over identification data: the
// house's model at the data's sample period, with the validation tuning of
// PredictionOptions (not the house's own, which would let the filter decide the figures).

#include "core/common/status.h"
#include "core/estimation/multizone_ekf.h"
#include "core/house/house.h"
#include "core/identification/identification.h"

namespace heatmpc {

StatusOr<MultiZoneEkf> PredictionEkf(const HouseConfig& house, const IdentificationData& data,
                                     const PredictionOptions& options);

}  // namespace heatmpc
