#include "server/automation/fetchers/tariffs.h"

namespace heatmpc::cli {
namespace {

// Days since 1970-01-01 of a civil date (proleptic Gregorian; Howard Hinnant's algorithm).
int64_t DaysFromCivil(int64_t y, int m, int d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

int64_t CivilYear(int64_t days) {
  days += 719468;
  const int64_t era = (days >= 0 ? days : days - 146096) / 146097;
  const int64_t doe = days - era * 146097;
  const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const int64_t mp = (5 * doy + 2) / 153;
  const int64_t m = mp + (mp < 10 ? 3 : -9);
  return yoe + era * 400 + (m <= 2);
}

// 01:00 UTC on the last Sunday of the month, s since the epoch.
int64_t LastSundayOneUtc(int64_t year, int month) {
  const int64_t next =
      month == 12 ? DaysFromCivil(year + 1, 1, 1) : DaysFromCivil(year, month + 1, 1);
  int64_t day = next - 1;
  // 1970-01-01 was a Thursday: weekday 0 = Sunday is (days + 4) mod 7.
  while (((day + 4) % 7 + 7) % 7 != 0) --day;
  return day * 86400 + 3600;
}

}  // namespace

int64_t DanishUtcOffsetS(int64_t utc_s) {
  const int64_t days = utc_s >= 0 ? utc_s / 86400 : (utc_s - 86399) / 86400;
  const int64_t year = CivilYear(days);
  const bool summer = utc_s >= LastSundayOneUtc(year, 3) && utc_s < LastSundayOneUtc(year, 10);
  return summer ? 7200 : 3600;
}

int DanishLocalHour(int64_t utc_s) {
  const int64_t local = utc_s + DanishUtcOffsetS(utc_s);
  return static_cast<int>(((local % 86400) + 86400) % 86400 / 3600);
}

double BillPriceDkkPerKwh(double spot_dkk_per_kwh, int64_t time_s, const TariffConfig& t) {
  double network = 0.0;
  if (t.network_tariff_dkk_per_kwh.size() == 24) {
    network = t.network_tariff_dkk_per_kwh[DanishLocalHour(time_s)];
  }
  return (spot_dkk_per_kwh + network + t.other_dkk_per_kwh) * t.vat_factor;
}

}  // namespace heatmpc::cli
