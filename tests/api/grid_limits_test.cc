// The grid operator's limits pushed over REST (PUT .../grid-limits, docs/installation.md):
// stored like a forecast, kept across a restart, bad bodies refused naming the field with
// nothing stored, and a pushed lock reaches the setpoints: the real control loop (its
// rule-based layer, cold rooms that want heat) keeps the heat pump off inside the lock.
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

using nlohmann::json;

const std::string kH = "/api/v1/houses/default";

class GridLimitsApi : public ApiFixture {
 protected:
  void SetUp() override {
    ControlLoopOptions options;
    options.use_mpc = false;  // the rule-based layer: cold rooms always ask for heat
    factory_ = service::MakeControlLoopEngineFactory(options);
    ApiFixture::SetUp();
  }
  static json Lock(int64_t from_s, int64_t to_s) {
    return {{"from", FormatTime(from_s)}, {"to", FormatTime(to_s)}, {"lock", true}};
  }
};

TEST_F(GridLimitsApi, APushedLockKeepsTheHeatPumpOffAndSurvivesARestart) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 18.0)).status, 200);
  EXPECT_TRUE(Json(Call("GET", kH + "/setpoints"))["heat_pump_on"].get<bool>())
      << "rooms at 18 C want heat";
  const json body = {{"intervals", json::array({Lock(kT0 + 900, kT0 + 3 * 3600)})}};
  api::Response r = Call("PUT", kH + "/grid-limits", body.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["pushed"].size(), 1u);
  EXPECT_EQ(Json(r)["in_force_next_48h"][0]["lock"], true);

  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 900, 18.0)).status, 200);
  json sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_FALSE(sp["heat_pump_on"].get<bool>()) << sp.dump();
  EXPECT_NE(sp["reason"].dump().find("grid lock"), std::string::npos) << sp.dump();

  Open();  // a restart keeps the pushed lock
  EXPECT_EQ(Json(Call("GET", kH + "/grid-limits"))["pushed"].size(), 1u);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 1800, 18.0)).status, 200);
  EXPECT_FALSE(Json(Call("GET", kH + "/setpoints"))["heat_pump_on"].get<bool>());

  // An empty list clears them.
  r = Call("PUT", kH + "/grid-limits", R"({"intervals":[]})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(Json(r)["pushed"].empty());
}

TEST_F(GridLimitsApi, BadBodiesNameTheFieldAndStoreNothing) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  const std::string from = FormatTime(kT0 + 3600), to = FormatTime(kT0 + 7200);
  const std::vector<std::pair<json, std::string>> bad = {
      {json::array(), ""},
      {json{{"windows", json::array()}}, "/windows"},
      {json{{"intervals", 3}}, "/intervals"},
      {json{{"intervals", {{{"from", from}, {"to", from}, {"lock", true}}}}}, "/intervals/0/to"},
      {json{{"intervals", {{{"from", "soon"}, {"to", to}, {"lock", true}}}}}, "/intervals/0/from"},
      {json{{"intervals", {{{"from", from}, {"to", to}}}}}, "/intervals/0"},
      {json{{"intervals",
             {{{"from", from}, {"to", to}, {"lock", true}, {"electric_power_max_w", 4200}}}}},
       "/intervals/0"},
      {json{{"intervals", {{{"from", from}, {"to", to}, {"electric_power_max_w", 0}}}}},
       "/intervals/0/electric_power_max_w"},
      {json{{"intervals", {{{"from", from}, {"to", to}, {"lock", false}}}}}, "/intervals/0/lock"},
      {json{{"intervals", {{{"from", from}, {"to", to}, {"lock", true}, {"why", "x"}}}}},
       "/intervals/0/why"},
  };
  for (const auto& [body, field] : bad) {
    const api::Response r = Call("PUT", kH + "/grid-limits", body.dump());
    EXPECT_EQ(r.status, 422) << body.dump() << " " << r.body;
    const json got = Json(r)["error"]["field"];
    EXPECT_EQ(got.is_null() ? std::string() : got.get<std::string>(), field)
        << body.dump() << " " << r.body;
  }
  // More locks on one day than max_locks_per_day (3 by default).
  json many = json::array();
  for (int k = 0; k < 4; ++k) many.push_back(Lock(kT0 + k * 7200, kT0 + k * 7200 + 1800));
  const api::Response r = Call("PUT", kH + "/grid-limits", json{{"intervals", many}}.dump());
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_NE(Json(r)["error"]["field"].get<std::string>().find("/intervals/"), std::string::npos)
      << r.body;
  EXPECT_TRUE(Json(Call("GET", kH + "/grid-limits"))["pushed"].empty()) << "nothing stored";
}

}  // namespace
}  // namespace heatmpc::testing
