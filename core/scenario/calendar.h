#pragma once
// Civil (proleptic Gregorian) UTC dates to and from Unix seconds, without the C library's
// time-zone state, so scenario code and file readers are deterministic and thread-safe.

#include <cstdint>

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
// "2021-01-04T06:15:00Z".
const char* FormatUtc(int64_t time_s, char (&buffer)[32]);

}  // namespace heatmpc
