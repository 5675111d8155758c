// The stored validation report (service/model_report.h): the single-zone block.
#include "service/model_report.h"

#include <gtest/gtest.h>

#include <cmath>

namespace heatmpc::service {
namespace {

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
