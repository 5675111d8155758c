#include "core/io/time_series_files.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "core/common/time.h"
#include "core/common/units.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The repository's copies of the scenario data sets (data/README.md); never skipped.
#define SCENARIO_DATA(var, rel) const std::string var = testing::ScenarioDataPath(rel)

TEST(NamedColumnCsv, ReadsDtuJanuary2021) {
  SCENARIO_DATA(path, "weather-dk-measured-dtu-lyngby/dtu_2021_01_hourly.csv");
  StatusOr<NamedColumnTable> t = ReadNamedColumnCsv(path, "Time(utc)", {"air_temperature", "GHI"});
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->time_s.size(), 744u);
  EXPECT_EQ(t->time_s.front(), UnixSecondsFromUtc({2021, 1, 1, 0, 0, 0}));
  double sum = 0.0, ghi = 0.0;
  int valid = 0, valid_ghi = 0;
  for (size_t i = 0; i < 744; ++i) {
    if (t->columns[0][i]) sum += *t->columns[0][i], ++valid;
    if (t->columns[1][i]) ghi += *t->columns[1][i], ++valid_ghi;
  }
  EXPECT_EQ(valid, 658);
  EXPECT_EQ(valid_ghi, 658);
  EXPECT_NEAR(sum / valid, 1.37, 0.005);
  EXPECT_NEAR(ghi / valid_ghi, 16.7, 0.05);
}

TEST(NamedColumnCsv, WeatherFillsShortGapsAndRejectsLongOnes) {
  SCENARIO_DATA(path, "weather-dk-measured-dtu-lyngby/dtu_2021_01_hourly.csv");
  StatusOr<NamedColumnTable> t = ReadNamedColumnCsv(path, "Time(utc)", {"air_temperature", "GHI"});
  ASSERT_TRUE(t.ok());
  const int64_t start = UnixSecondsFromUtc({2021, 1, 1, 0, 0, 0});
  StatusOr<std::vector<WeatherPoint>> w =
      WeatherFromColumns(*t, "air_temperature", "GHI", start, start + 27 * 86400);
  ASSERT_TRUE(w.ok()) << w.status().message();
  EXPECT_EQ(w->size(), 27u * 24 + 1);
  for (const WeatherPoint& p : *w) EXPECT_GE(p.solar_irradiance_w_m2, 0.0);
  // The data stop on 28 January: the whole month cannot be filled.
  StatusOr<std::vector<WeatherPoint>> month =
      WeatherFromColumns(*t, "air_temperature", "GHI", start, start + 31 * 86400);
  EXPECT_FALSE(month.ok());
}

TEST(ElspotPrices, ReadsDk2January2021) {
  SCENARIO_DATA(path, "prices-dk2-2020-2022/Elspotprices_DK2_winters_2020-2022.csv");
  StatusOr<std::vector<PricePoint>> p = ReadElspotPrices(path, "DK2");
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->size(), 6528u);
  // January 2021 in Danish local time: 2020-12-31 23:00 .. 2021-01-31 22:00 UTC.
  const int64_t from = UnixSecondsFromUtc({2020, 12, 31, 23, 0, 0});
  const int64_t to = UnixSecondsFromUtc({2021, 1, 31, 23, 0, 0});
  double sum = 0.0;
  int count = 0;
  for (const PricePoint& x : *p) {
    if (x.time_s >= from && x.time_s < to) sum += x.price_dkk_per_kwh, ++count;
  }
  EXPECT_EQ(count, 744);
  EXPECT_NEAR(sum / count * 1000.0, 378.3, 0.1);  // DKK/MWh
  for (size_t i = 1; i < p->size(); ++i) EXPECT_LT((*p)[i - 1].time_s, (*p)[i].time_s);
}

TEST(ElspotPrices, FiltersTheArea) {
  SCENARIO_DATA(path, "prices-dk1-dk2-2024/Elspotprices_DK1_DK2_2024_winter.csv");
  StatusOr<std::vector<PricePoint>> dk1 = ReadElspotPrices(path, "DK1");
  ASSERT_TRUE(dk1.ok()) << dk1.status().message();
  EXPECT_EQ(dk1->size(), 3649u);
  EXPECT_FALSE(ReadElspotPrices(path, "SE3").ok());
}

TEST(Epw, ReadsCopenhagenIwec) {
  SCENARIO_DATA(path, "weather-dk-iwec/DNK_Copenhagen.061800_IWEC.epw");
  StatusOr<std::vector<WeatherPoint>> w = ReadEpwWeather(path, 2021);
  ASSERT_TRUE(w.ok()) << w.status().message();
  ASSERT_EQ(w->size(), 8760u);
  // Local standard time UTC+1, hour 1 covers 00-01 local: the first point is 23:00 UTC.
  EXPECT_EQ(w->front().time_s, UnixSecondsFromUtc({2020, 12, 31, 23, 0, 0}));
  double t = 0.0, g = 0.0;
  for (size_t i = 0; i < 744; ++i) {
    t += CelsiusFromKelvin((*w)[i].outdoor_temperature_k);
    g += (*w)[i].solar_irradiance_w_m2;
  }
  EXPECT_NEAR(t / 744, 1.48, 0.01);
  EXPECT_NEAR(g / 744, 19.4, 0.1);
}

TEST(TimeValueCsv, ReadsWithAndWithoutHeader) {
  const std::string path = WriteTemp("tv.csv",
                                     "time,value\n2021-01-01T01:00:00Z,2.5\n"
                                     "2021-01-01 00:00,1.5\n1609466400,3.5\n");
  StatusOr<std::vector<TimeValue>> v = ReadTimeValueCsv(path);
  ASSERT_TRUE(v.ok()) << v.status().message();
  ASSERT_EQ(v->size(), 3u);
  EXPECT_EQ((*v)[0].value, 1.5);  // sorted
  EXPECT_EQ((*v)[2].time_s, 1609466400);
}

TEST(UtcTime, SecondsOutsideTheYears0000To9999AreNoTime) {
  EXPECT_EQ(ParseUtcTime("1609459200"), 1609459200);
  EXPECT_EQ(ParseUtcTime("253402300799"), 253402300799);  // 9999-12-31T23:59:59Z
  EXPECT_EQ(ParseUtcTime("253402300800"), std::nullopt);
  EXPECT_EQ(ParseUtcTime("1e300"), std::nullopt);  // was an undefined cast to int64
  EXPECT_EQ(ParseUtcTime("-1e300"), std::nullopt);
}

TEST(NamedColumnCsv, ADuplicateTimeIsRejected) {
  // Two rows at one time made a zero-length gap, and filling it gave NaN weather.
  const std::string path = WriteTemp("duplicate.csv",
                                     "t,x,g\n2021-01-01 00:00,1,0\n2021-01-01 01:00,,\n"
                                     "2021-01-01 01:00,3,0\n");
  StatusOr<NamedColumnTable> t = ReadNamedColumnCsv(path, "t", {"x", "g"});
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("duplicate time 2021-01-01T01:00:00Z"), std::string::npos)
      << t.status().message();
}

TEST(MalformedFiles, AreRejectedWithLineAndColumn) {
  {
    const std::string path =
        WriteTemp("bad_number.csv", "time,value\n2021-01-01 00:00,1\n2021-01-01 01:00,abc\n");
    StatusOr<std::vector<TimeValue>> v = ReadTimeValueCsv(path);
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.status().message().find(":3, column 2"), std::string::npos) << v.status().message();
  }
  {
    const std::string path = WriteTemp("bad_time.csv", "t,x\n2021-13-01 00:00,1\n");
    StatusOr<NamedColumnTable> t = ReadNamedColumnCsv(path, "t", {"x"});
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.status().message().find(":2, column 1"), std::string::npos) << t.status().message();
  }
  {
    const std::string path = WriteTemp("missing_col.csv", "t,x\n2021-01-01 00:00,1\n");
    StatusOr<NamedColumnTable> t = ReadNamedColumnCsv(path, "t", {"GHI"});
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.status().message().find("GHI"), std::string::npos);
  }
  {
    const std::string path = WriteTemp("short_row.csv", "t,x,y\n2021-01-01 00:00,1\n");
    EXPECT_FALSE(ReadNamedColumnCsv(path, "t", {"x"}).ok());
  }
  {
    const std::string path = WriteTemp("elspot.csv",
                                       "HourUTC;HourDK;PriceArea;SpotPriceDKK;SpotPriceEUR\n"
                                       "2021-01-01 00:00;2021-01-01 01:00;DK2;12x,5;1,0\n");
    StatusOr<std::vector<PricePoint>> p = ReadElspotPrices(path, "DK2");
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.status().message().find(":2, column 4"), std::string::npos) << p.status().message();
    EXPECT_FALSE(ReadElspotPrices(WriteTemp("notelspot.csv", "a,b\n1,2\n"), "DK2").ok());
  }
  {
    StatusOr<std::vector<WeatherPoint>> w = ReadEpwWeather(WriteTemp("bad.epw", "hello\n"), 2021);
    ASSERT_FALSE(w.ok());
    EXPECT_NE(w.status().message().find("LOCATION"), std::string::npos);
  }
  EXPECT_EQ(ReadTimeValueCsv("/nonexistent/file.csv").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace heatmpc
