#include "service/model_report.h"

#include <gtest/gtest.h>

#include <cmath>

namespace heatmpc::service {
namespace {

// The stored report's measured-against-predicted series: the times once, degrees Celsius
// to 0.01 K, null where a room was not measured; absent when the fit produced none.
TEST(ModelReport, HoldoutSeriesAreCompactCelsiusWithNullsForMissing) {
  IdentificationResult r;
  r.holdout_start_s = 1610323200;  // 2021-01-11T00:00:00Z
  r.holdout_sample_time_s = 900.0;
  r.holdout_origin_every_s = 86400.0;
  r.holdout_series.push_back(
      {"0.1", {294.15, NAN, 294.2549}, {294.0, 294.1, 294.12345}, {294.16, 294.17, 294.18}});
  const nlohmann::json j = IdentificationReportJson(r, nullptr);
  const nlohmann::json& s = j.at("holdout_series");
  EXPECT_EQ(s["start"], "2021-01-11T00:00:00Z");
  EXPECT_EQ(s["step_s"], 900.0);
  EXPECT_EQ(s["origin_every_s"], 86400.0);
  ASSERT_EQ(s["rooms"].size(), 1u);
  const nlohmann::json& room = s["rooms"][0];
  EXPECT_EQ(room["room"], "0.1");
  EXPECT_EQ(room["measured_c"].dump(), "[21.0,null,21.1]");
  EXPECT_EQ(room["old_c"].dump(), "[20.85,20.95,20.97]");
  EXPECT_EQ(room["new_c"].dump(), "[21.01,21.02,21.03]");

  r.holdout_series.clear();
  EXPECT_FALSE(IdentificationReportJson(r, nullptr).contains("holdout_series"));
}

}  // namespace
}  // namespace heatmpc::service
