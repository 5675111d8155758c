#include "core/common/time.h"

#include <gtest/gtest.h>

namespace heatmpc {
namespace {

TEST(Time, ParsesZAndOffsetsAndFormatsUtc) {
  EXPECT_EQ(ParseTime("2021-01-04T06:15:00Z"), 1609740900);
  EXPECT_EQ(ParseTime("2021-01-04T07:15:00+01:00"), 1609740900);
  EXPECT_EQ(ParseTime("2021-01-04T05:45:00.999-0030"), 1609740900);
  EXPECT_EQ(FormatTime(1609740900), "2021-01-04T06:15:00Z");
  EXPECT_EQ(FormatTime(951782400), "2000-02-29T00:00:00Z");
  for (const char* bad :
       {"2021-01-04T06:15:00", "2021-02-30T00:00:00Z", "2021-01-04 06:15:00Z",
        "2021-13-01T00:00:00Z", "2021-01-04T24:00:00Z", "x", "", "2021-01-04T06:15:00Zjunk"}) {
    EXPECT_FALSE(ParseTime(bad).has_value()) << bad;
  }
}

TEST(Time, FloorsToPeriodsAlsoBeforeTheEpoch) {
  EXPECT_EQ(FloorToMultiple(1609740900 + 899, 900), 1609740900);
  EXPECT_EQ(FloorToMultiple(-1, 900), -900);
  EXPECT_EQ(FloorToMultiple(-900, 900), -900);
  EXPECT_EQ(FloorToMultiple(0, 3600), 0);
}

}  // namespace
}  // namespace heatmpc
