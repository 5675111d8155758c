#pragma once
// ISO-8601 times for the API (API.md, "Conventions"): output is always UTC with a "Z"
// ("2021-01-04T06:15:00Z"); input may carry "Z" or an explicit offset ("+01:00", "-0230")
// and optional fractional seconds (truncated toward the earlier second).

#include <cstdint>
#include <optional>
#include <string>

namespace heatmpc::api {

// Seconds since the Unix epoch, or nullopt when text is not an ISO-8601 date-time with a
// zone designator.
std::optional<int64_t> ParseTime(const std::string& text);
std::string FormatTime(int64_t time_s);

}  // namespace heatmpc::api
