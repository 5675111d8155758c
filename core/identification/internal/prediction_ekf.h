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

// The room air temperatures the house predicts for every sample k in [from, end), K (per
// room, end - from values): at each origin (from, from + segment_samples, ...) the EKF's
// estimate, then the model open loop with the recorded inputs up to the next origin, heat
// disturbances held, as PredictionRmsK predicts.
StatusOr<std::vector<std::vector<double>>> SegmentPredictionsK(const HouseConfig& house,
                                                               const IdentificationData& data,
                                                               int from, int segment_samples,
                                                               const PredictionOptions& options);

}  // namespace heatmpc
