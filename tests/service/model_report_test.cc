// The stored validation report (service/model_report.h): the holdout series and the
// single-zone block.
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

TEST(ModelReport, CarriesTheSingleZoneFitWithItsOwnVerdict) {
  IdentificationResult r;
  r.horizons_h = {1.0, 6.0, 24.0};
  r.accepted = true;
  r.single_zone.fitted = true;
  r.single_zone.accepted = false;
  r.single_zone.reason = "rejected: too little improvement";
  r.single_zone.old_rms_k = {0.1, 0.2, 0.3};
  r.single_zone.new_rms_k = {0.1, 0.2, NAN};
  r.single_zone.parameters.push_back(
      {"/single_zone/ambient_conductance_w_per_k", 104.0, 92.0, NAN});
  const nlohmann::json j = IdentificationReportJson(r, nullptr);
  const nlohmann::json& sz = j.at("single_zone");
  EXPECT_TRUE(j["accepted"].get<bool>());
  EXPECT_TRUE(sz["fitted"].get<bool>());
  EXPECT_FALSE(sz["accepted"].get<bool>());
  EXPECT_EQ(sz["reason"], "rejected: too little improvement");
  EXPECT_DOUBLE_EQ(sz["old_rms_k"]["24h"].get<double>(), 0.3);
  EXPECT_TRUE(sz["new_rms_k"]["24h"].is_null());  // not measured: null, not NaN
  ASSERT_EQ(sz["parameters"].size(), 1u);
  EXPECT_EQ(sz["parameters"][0]["path"], "/single_zone/ambient_conductance_w_per_k");
  EXPECT_DOUBLE_EQ(sz["parameters"][0]["new"].get<double>(), 92.0);
  EXPECT_TRUE(sz["parameters"][0]["std_error"].is_null());
  // Not fitted: the block is there with the reason and no figures.
  r.single_zone = SingleZoneIdentification{};
  r.single_zone.reason = "not fitted: fit_single_zone is off";
  const nlohmann::json off = IdentificationReportJson(r, nullptr)["single_zone"];
  EXPECT_FALSE(off["fitted"].get<bool>());
  EXPECT_TRUE(off["old_rms_k"].empty());
  EXPECT_EQ(off["reason"], "not fitted: fit_single_zone is off");
}

}  // namespace
}  // namespace heatmpc::service
