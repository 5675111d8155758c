#pragma once
// Civil (proleptic Gregorian) UTC dates to and from Unix seconds, without the C library's
// time-zone state, so scenario code, file readers and the API are deterministic and
// thread-safe; and the one ISO-8601 form people and clients read times in (docs/api.md,
// "Conventions"): output always UTC with a "Z" ("2021-01-04T06:15:00Z"); input may carry
// "Z" or an explicit offset ("+01:00", "-0230") and optional fractional seconds.

#include <cstdint>
#include <optional>
#include <string>

namespace heatmpc {

struct UtcDateTime {
  int year = 1970;
  int month = 1;  // 1..12
  int day = 1;    // 1..31
  int hour = 0;
  int minute = 0;
  int second = 0;
};

inline constexpr int64_t kSecondsPerDay = 86400;

// The start of the period of length period_s (> 0) that contains t: t rounded down to a
// multiple of period_s, also for negative t (a slot or an hour start).
constexpr int64_t FloorToMultiple(int64_t t, int64_t period_s) {
  int64_t q = t / period_s;
  if (t % period_s != 0 && t < 0) --q;
  return q * period_s;
}

// Days since 1970-01-01 of a civil date (H. Hinnant's days_from_civil).
constexpr int64_t DaysFromCivil(int year, int month, int day) {
  const int y = year - (month <= 2 ? 1 : 0);
  const int era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = y - era * 400;
  const int doy = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return static_cast<int64_t>(era) * 146097 + doe - 719468;
}

constexpr int64_t UnixSecondsFromUtc(const UtcDateTime& t) {
  return DaysFromCivil(t.year, t.month, t.day) * kSecondsPerDay + t.hour * 3600 + t.minute * 60 +
         t.second;
}

UtcDateTime UtcFromUnixSeconds(int64_t time_s);
// Day of the year, 1 = 1 January.
int DayOfYear(int64_t time_s);
// "2021-01-04T06:15:00Z"; any int64 (years beyond 9999 print with more digits).
std::string FormatTime(int64_t time_s);
// Seconds since the Unix epoch, or nullopt when text is not an ISO-8601 date-time
// (YYYY-MM-DDThh:mm:ss[.fff][Z|+hh:mm|-hhmm]) with a zone designator. Fractional seconds
// are truncated toward the earlier second.
std::optional<int64_t> ParseTime(const std::string& text);

}  // namespace heatmpc
