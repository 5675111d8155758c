#pragma once
// The JSON report of one identification (IdentificationResult): what `heatmpc identify
// --json` writes and what a stored model version keeps (docs/identification.md).
//
// Thread-safety: free functions on plain values.

#include <nlohmann/json.hpp>
#include <vector>

#include "core/identification/identification.h"

namespace heatmpc::service {

// physical, if given: per room and horizon the RMS of a third house (the twin's own
// values in `heatmpc identify --simulate-seed`), reported as physical_rms_k.
nlohmann::json IdentificationReportJson(const IdentificationResult& r,
                                        const std::vector<std::vector<double>>* physical);

}  // namespace heatmpc::service
