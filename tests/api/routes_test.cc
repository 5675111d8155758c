// Routing, access rules, limits and the handlers of docs/api.md, through the Router with a fake
// engine (no sockets, no solvers).
#include <algorithm>
#include <fstream>
#include <map>

#include "api/openapi.h"
#include "core/common/units.h"
#include "core/control/thermostat_estimate.h"
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";

using ApiRoutes = ApiFixture;

TEST_F(ApiRoutes, EveryRegisteredRouteIsInTheOpenApiDocumentAndNoOther) {
  const nlohmann::json doc = api::OpenApiDocument();
  std::set<std::string> registered, documented;
  for (const api::Route& r : router_->routes()) {
    std::string path = r.pattern;
    if (auto plus = path.find("+}"); plus != std::string::npos) path.erase(plus, 1);
    std::string method = r.method;
    for (char& c : method) c = static_cast<char>(std::tolower(c));
    registered.insert(method + " " + path);
  }
  for (const auto& [path, item] : doc["paths"].items()) {
    for (const auto& [method, op] : item.items()) {
      documented.insert(method + " " + path);
      EXPECT_TRUE(op.contains("responses")) << path;
    }
  }
  EXPECT_EQ(registered, documented);
}

TEST_F(ApiRoutes, UnknownPathIs404AndWrongMethodIs405WithTheErrorShape) {
  api::Response r = Call("GET", "/api/v1/nope");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(Json(r)["error"]["code"], "not_found");
  r = Call("DELETE", kH + "/setpoints");
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(Call("GET", "/api/v1/houses/other/setpoints").status, 404);
}

TEST_F(ApiRoutes, WritesNeedTheTokenAndChangeNothingWithoutIt) {
  EXPECT_EQ(Call("PUT", kH + "/references", R"({"rooms":{"0.1":25}})", false).status, 401);
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.1"], 21.0);
  EXPECT_EQ(Call("GET", kH + "/setpoints", "", false).status, 200);  // reads open
}

TEST_F(ApiRoutes, ReadTokenClosesReadsButNotHealth) {
  read_token_ = "reader";
  Open();
  EXPECT_EQ(Call("GET", kH + "/setpoints", "", false).status, 401);
  EXPECT_EQ(Call("GET", kH + "/setpoints").status, 200);  // the write token reads too
  EXPECT_EQ(Call("GET", "/api/v1/health", "", false).status, 200);
  EXPECT_EQ(Call("GET", "/openapi.json", "", false).status, 200) << "no house data in it";
}

// A refusal says which kind it is, in words a person can act on.
TEST_F(ApiRoutes, MissingRefusedAndReadOnlyTokensAreToldApart) {
  read_token_ = "reader";
  Open();
  api::Request r;
  r.method = "PUT";
  r.path = kH + "/references";
  r.body = R"({"rooms":{"0.1":22}})";
  r.headers["content-type"] = "application/json";
  api::Response missing = router_->Handle(r);
  EXPECT_EQ(missing.status, 401);
  EXPECT_EQ(Json(missing)["error"]["code"], "token_missing");
  EXPECT_EQ(missing.headers["WWW-Authenticate"], "Bearer");
  r.headers["authorization"] = "Bearer nonsense";
  api::Response refused = router_->Handle(r);
  EXPECT_EQ(refused.status, 401);
  EXPECT_EQ(Json(refused)["error"]["code"], "token_refused");
  r.headers["authorization"] = "Bearer reader";
  api::Response read_only = router_->Handle(r);
  EXPECT_EQ(read_only.status, 401)
      << "docs/api.md: 401 for a missing or wrong token; the code tells which";
  EXPECT_EQ(Json(read_only)["error"]["code"], "read_only_token");
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.1"], 21.0) << "nothing changed";
}

TEST_F(ApiRoutes, BodyLimitsAndContentTypeAndMalformedJson) {
  EXPECT_EQ(Call("POST", kH + "/measurements", std::string(70 * 1024, ' ')).status, 413);
  EXPECT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20), true, "text/plain").status, 415);
  EXPECT_EQ(Call("POST", kH + "/measurements", "{\"time\":").status, 400);
  std::string many = "{\"samples\":[";
  for (int i = 0; i < 6; ++i) {
    if (i > 0) many += ',';
    many += Sample(kT0 + i * 60, 20);
  }
  EXPECT_EQ(Call("POST", kH + "/measurements", many + "]}").status, 413);
  EXPECT_EQ(
      Json(Call("GET",
                kH + "/history?series=room_temperature_c.0.1"))["series"]["room_temperature_c.0.1"]
          .size(),
      0u);
}

TEST_F(ApiRoutes, NewSlotRunsOneStepAndLaterSamplesInTheSlotDoNot) {
  FakeControlEngine::steps = 0;
  api::Response r = Call("POST", kH + "/measurements", Sample(kT0, 20.0));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["control_steps_run"], 1);
  r = Call("POST", kH + "/measurements", Sample(kT0 + 300, 20.0));
  EXPECT_EQ(Json(r)["control_steps_run"], 0);
  r = Call("POST", kH + "/measurements",
           "{\"samples\":[" + Sample(kT0 + 900, 20) + "," + Sample(kT0 + 1800, 20) + "]}");
  EXPECT_EQ(Json(r)["accepted"], 2);
  EXPECT_EQ(Json(r)["control_steps_run"], 2);
  EXPECT_EQ(FakeControlEngine::steps, 3);
  const nlohmann::json sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_EQ(sp["time"], "2021-01-04T00:30:00Z");
  EXPECT_EQ(sp["valid_until"], "2021-01-04T00:45:00Z");
  EXPECT_EQ(sp["source"], "fallback");
  EXPECT_EQ(sp["reason"], "fake engine");
  EXPECT_EQ(sp["computed_at"], FormatTime(kNowS));
}

TEST_F(ApiRoutes, LateDataIsStoredButNeverRewritesIssuedSetpoints) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 1800, 20.0)).status, 200);
  FakeControlEngine::steps = 0;
  api::Response r = Call("POST", kH + "/measurements", Sample(kT0, 25.0));
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(Json(r)["control_steps_run"], 0);
  EXPECT_EQ(FakeControlEngine::steps, 0);
  EXPECT_EQ(Json(Call("GET", kH + "/setpoints"))["time"], "2021-01-04T00:30:00Z");
  EXPECT_EQ(Call("POST", kH + "/control/step", R"({"time":"2021-01-04T00:10:00Z"})").status, 409);
  EXPECT_EQ(
      Json(Call("GET",
                kH + "/history?series=room_temperature_c.0.1"))["series"]["room_temperature_c.0.1"]
          .size(),
      2u);
}

TEST_F(ApiRoutes, ReferencesRespondInTheNextStepAndRefusalsChangeNothing) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  EXPECT_TRUE(Json(Call("GET", kH + "/setpoints"))["valves_open"]["0.1"]);
  api::Response bad = Call("PUT", kH + "/references", R"({"rooms":{"0.1":19,"9.9":20}})");
  EXPECT_EQ(bad.status, 422);
  EXPECT_EQ(Json(bad)["error"]["field"], "/rooms/9.9");
  bad = Call("PUT", kH + "/references", R"({"rooms":{"0.1":29}})");
  EXPECT_EQ(Json(bad)["error"]["field"], "/rooms/0.1");
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.1"], 21.0);
  api::Response ok = Call("PUT", kH + "/references", R"({"rooms":{"0.1":19}})");
  ASSERT_EQ(ok.status, 200);
  EXPECT_EQ(Json(ok)["rooms"]["0.1"], 19.0);
  EXPECT_EQ(Json(ok)["rooms"]["0.2"], 21.0);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 900, 20.0)).status, 200);
  const nlohmann::json sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_FALSE(sp["valves_open"]["0.1"]);
  EXPECT_TRUE(sp["valves_open"]["0.2"]);
}

TEST_F(ApiRoutes, RestartResumesLoopStateReferencesAndForecasts) {
  ASSERT_EQ(Call("PUT", kH + "/references", R"({"rooms":{"1.4":23.5}})").status, 200);
  ASSERT_EQ(Call("PUT", kH + "/forecasts/prices",
                 R"({"points":[{"time":"2021-01-04T00:00:00Z","price_dkk_per_kwh":0.5},)"
                 R"({"time":"2021-01-04T01:00:00Z","price_dkk_per_kwh":0.7}]})")
                .status,
            200);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 900, 20.0)).status, 200);
  Open();
  EXPECT_EQ(Json(Call("GET", kH + "/setpoints"))["time"], "2021-01-04T00:15:00Z");
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["1.4"], 23.5);
  EXPECT_EQ(Json(Call("GET", kH + "/forecasts/prices"))["points"].size(), 2u);
  EXPECT_EQ(Call("POST", kH + "/control/step", R"({"time":"2021-01-04T00:20:00Z"})").status, 409);
  EXPECT_EQ(Call("POST", kH + "/control/step", R"({"time":"2021-01-04T00:30:00Z"})").status, 200);
}

TEST_F(ApiRoutes, ForecastPutReplacesFromItsFirstPointOn) {
  auto put = [&](const std::string& points) {
    return Call("PUT", kH + "/forecasts/weather", "{\"points\":[" + points + "]}").status;
  };
  ASSERT_EQ(put(R"({"time":"2021-01-04T00:00:00Z","outdoor_temperature_c":1},)"
                R"({"time":"2021-01-04T01:00:00Z","outdoor_temperature_c":2},)"
                R"({"time":"2021-01-04T02:00:00Z","outdoor_temperature_c":3})"),
            200);
  ASSERT_EQ(put(R"({"time":"2021-01-04T01:00:00Z","outdoor_temperature_c":-5})"), 200);
  const nlohmann::json f = Json(Call("GET", kH + "/forecasts/weather?from=2021-01-01T00:00:00Z"));
  ASSERT_EQ(f["points"].size(), 2u);
  EXPECT_DOUBLE_EQ(f["points"][0]["outdoor_temperature_c"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(f["points"][1]["outdoor_temperature_c"].get<double>(), -5.0);
  EXPECT_EQ(put(R"({"time":"2021-01-04T01:00:00Z","outdoor_temperature_c":"x"})"), 422);
}

TEST_F(ApiRoutes, TimesFarInTheFutureOrBeforeTheHorizonAre422) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  api::Response r = Call("POST", kH + "/measurements", Sample(kNowS + 3 * 86400, 20.0));
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(Json(r)["error"]["code"], "time_in_future");
  EXPECT_EQ(Json(r)["error"]["field"], "/time");
  r = Call("POST", kH + "/measurements", Sample(kT0 - 8 * 86400, 20.0));
  EXPECT_EQ(Json(r)["error"]["code"], "before_horizon");
}

TEST_F(ApiRoutes, HistoryJsonCsvAndKpis) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 900, 22.0)).status, 200);
  api::Response csv = Call("GET", kH + "/history?series=room_temperature_c.0.1&format=csv");
  EXPECT_EQ(csv.content_type, "text/csv; charset=utf-8");
  EXPECT_EQ(csv.body,
            "series,time,value\nroom_temperature_c.0.1,2021-01-04T00:00:00Z,20\n"
            "room_temperature_c.0.1,2021-01-04T00:15:00Z,22\n");
  EXPECT_EQ(Call("GET", kH + "/history?series=nope").status, 422);
  EXPECT_EQ(Call("GET", kH + "/history?series=outdoor_temperature_c&from=soon").status, 422);
  const nlohmann::json k =
      Json(Call("GET", kH + "/kpis?from=2021-01-04T00:00:00Z&to=2021-01-04T00:30:00Z"));
  // Deviations -1 K and +1 K from 21 C in all rooms: RMS 1 K, nothing outside the 1 K band.
  EXPECT_NEAR(k["comfort_rms_k"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(k["discomfort_kh"].get<double>(), 0.0, 1e-12);
  // 1000 W for 2 x 15 minutes.
  EXPECT_NEAR(k["energy_kwh"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(k["fallback_steps"], 2);
  EXPECT_EQ(k["compressor_starts"], 0) << "known (the power was on throughout), not null";
  // What the samples did not carry is unknown, not zero.
  EXPECT_TRUE(k["heat_kwh"].is_null()) << "no supply, return or valves";
  EXPECT_TRUE(k["pv_kwh"].is_null()) << "no PV reported";
  EXPECT_TRUE(k["low_load_stops"].is_null()) << "measured data cannot tell them";
  EXPECT_EQ(k["heat_known_hours"], 0.0);
  EXPECT_TRUE(k["thermostat_estimate"].is_null()) << "no outdoor temperature, measured or forecast";
  EXPECT_TRUE(k["export_income_dkk"].is_null()) << "no export rule";
  // A window with no data at all knows no energy and no starts either.
  const nlohmann::json empty =
      Json(Call("GET", kH + "/kpis?from=2021-01-05T00:00:00Z&to=2021-01-05T01:00:00Z"));
  EXPECT_TRUE(empty["energy_kwh"].is_null());
  EXPECT_TRUE(empty["compressor_starts"].is_null());
  EXPECT_TRUE(empty["comfort_rms_k"].is_null());
}

// The money view compares each past day with what the thermostat would have cost: the
// estimate (core/control/thermostat_estimate.h) over the hours the outdoor temperature, the
// references and the electric power are known, at the same prices.
TEST_F(ApiRoutes, KpisCompareThePastWithTheThermostatEstimateAtTheSamePrices) {
  ASSERT_EQ(Call("PUT", kH + "/forecasts/weather",
                 R"({"points":[{"time":"2021-01-04T00:00:00Z","outdoor_temperature_c":-5}]})")
                .status,
            200);
  ASSERT_EQ(Call("PUT", kH + "/forecasts/prices",
                 R"({"points":[{"time":"2021-01-04T00:00:00Z","price_dkk_per_kwh":2.0}]})")
                .status,
            200);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 21.0)).status, 200);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 900, 21.0)).status, 200);
  const nlohmann::json k =
      Json(Call("GET", kH + "/kpis?from=2021-01-04T00:00:00Z&to=2021-01-04T00:30:00Z"));
  ASSERT_TRUE(k["thermostat_estimate"].is_object()) << k.dump();
  const nlohmann::json& t = k["thermostat_estimate"];
  EXPECT_EQ(t["method"], "steady_state");
  EXPECT_NEAR(t["known_hours"].get<double>(), 0.5, 1e-9);
  const HouseConfig& house = DefaultHouse();
  const double electric_w = SteadyThermostatEstimate(house).ElectricPowerW(
      kT0, KelvinFromCelsius(house.comfort.default_reference_c), KelvinFromCelsius(-5.0), 0.0);
  EXPECT_NEAR(t["energy_kwh"].get<double>(), electric_w / 1000.0 * 0.5, 1e-9);
  EXPECT_NEAR(t["cost_dkk"].get<double>(), 2.0 * electric_w / 1000.0 * 0.5, 1e-9);
  EXPECT_NEAR(t["cost_same_hours_dkk"].get<double>(), 2.0 * 1.0 * 0.5, 1e-9) << "1000 W";
  EXPECT_NEAR(t["savings_dkk"].get<double>(),
              t["cost_dkk"].get<double>() - t["cost_same_hours_dkk"].get<double>(), 1e-12);
}

// The bill's price and export (docs/prices.md): with tariffs whose uploads are spot prices,
// the stored price is the bill's, and PV the heat pump leaves for the grid earns the spot
// price behind it less the fee, counted apart from the cost.
TEST_F(ApiRoutes, SpotUploadsGetTheTariffsAndPvExportsEarnTheExportPrice) {
  const nlohmann::json sources = {{"tariffs",
                                   {{"network_tariff_dkk_per_kwh", std::vector<double>(24, 0.2)},
                                    {"other_dkk_per_kwh", 0.9},
                                    {"vat_factor", 1.25},
                                    {"uploaded_prices_are_spot", true},
                                    {"export_rule", "spot_minus_fee"},
                                    {"export_fee_dkk_per_kwh", 0.1}}}};
  ASSERT_EQ(Call("PUT", kH + "/forecast-sources", sources.dump()).status, 200);
  api::Response put =
      Call("PUT", kH + "/forecasts/prices",
           R"({"points":[{"time":"2021-01-04T00:00:00Z","price_dkk_per_kwh":0.5}]})");
  ASSERT_EQ(put.status, 200) << put.body;
  EXPECT_EQ(Json(put)["stored_as"], "spot_plus_tariffs");
  const nlohmann::json stored =
      Json(Call("GET", kH + "/forecasts/prices?from=2021-01-04T00:00:00Z"));
  ASSERT_EQ(stored["points"].size(), 1u);
  EXPECT_NEAR(stored["points"][0]["price_dkk_per_kwh"].get<double>(), (0.5 + 0.2 + 0.9) * 1.25,
              1e-12);
  for (int64_t t : {kT0, kT0 + 900}) {
    nlohmann::json sample = nlohmann::json::parse(Sample(t, 21.0));
    sample["pv_power_w"] = 1500.0;  // 1000 W to the heat pump, 500 W to the grid
    ASSERT_EQ(Call("POST", kH + "/measurements", sample.dump()).status, 200);
  }
  const nlohmann::json k =
      Json(Call("GET", kH + "/kpis?from=2021-01-04T00:00:00Z&to=2021-01-04T00:30:00Z"));
  EXPECT_NEAR(k["export_energy_kwh"].get<double>(), 0.25, 1e-9);
  EXPECT_NEAR(k["export_income_dkk"].get<double>(), 0.25 * (0.5 - 0.1), 1e-9);
  EXPECT_NEAR(k["cost_dkk"].get<double>(), 0.0, 1e-12) << "nothing bought";
}

// The catalogue says how long a point counts for: the dashboard breaks lines where the
// KPIs stop counting.
TEST_F(ApiRoutes, CatalogueGivesEachSeriesItsHoldTime) {
  const auto catalogue = Json(Call("GET", kH + "/history/series"))["catalogue"];
  std::map<std::string, double> hold_s;
  for (const auto& e : catalogue) hold_s[e["name"]] = e["hold_s"].get<double>();
  EXPECT_EQ(hold_s.at("room_temperature_c.0.1"), 1800.0) << "two 15-minute slots";
  EXPECT_EQ(hold_s.at("forecast.price_dkk_per_kwh"), 2.0 * 86400.0);
  EXPECT_EQ(hold_s.at("forecast.outdoor_temperature_c"), 7200.0);
}

TEST_F(ApiRoutes, CreateHouseFromAHouseFileAndRefuseDuplicates) {
  nlohmann::json file = nlohmann::json::parse(HouseToJson(DefaultHouse()));
  file["id"] = "annex";
  api::Response r = Call("POST", "/api/v1/houses", file.dump());
  ASSERT_EQ(r.status, 201) << r.body;
  EXPECT_EQ(Call("POST", "/api/v1/houses", file.dump()).status, 409);
  file["id"] = "broken";
  file["rooms"][0]["floor_capacity_j_per_k"] = -1.0;
  r = Call("POST", "/api/v1/houses", file.dump());
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(Json(r)["error"]["field"], "/rooms/0/floor_capacity_j_per_k");
  EXPECT_EQ(Json(Call("GET", "/api/v1/houses")).size(), 2u);
  EXPECT_EQ(Json(Call("GET", "/api/v1/houses/annex"))["status"]["setpoint_source"], "initial");
}

TEST_F(ApiRoutes, StaticFilesStayInsideTheirFolder) {
  std::filesystem::create_directories(dir_ / "web" / "js");
  std::ofstream(dir_ / "web" / "js" / "app.js") << "x=1";
  std::ofstream(dir_ / "secret.txt") << "no";
  api::Response r = Call("GET", "/static/js/app.js");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "x=1");
  EXPECT_EQ(r.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(Call("GET", "/static/../secret.txt").status, 404);
  EXPECT_EQ(Call("GET", "/static/js/../../secret.txt").status, 404);
  EXPECT_EQ(Call("GET", "/static/missing.js").status, 404);
  EXPECT_NE(Call("GET", "/").body.find("not built"), std::string::npos);
  std::ofstream(dir_ / "web" / "index.html") << "<h1>dash</h1>";
  EXPECT_EQ(Call("GET", "/").body, "<h1>dash</h1>");
}

}  // namespace
}  // namespace heatmpc::testing

namespace heatmpc::testing {
namespace {

// The dashboard compares delivered heat with the plan and shows grid power: both are
// derived from the sample (eq. 7.3 over the circuits reported open; max(P_e - P_pv, 0)).
TEST_F(ApiRoutes, DeliveredHeatAndGridPowerAreDerivedFromTheSample) {
  const std::string sample = R"({"time":"2021-01-04T00:00:00Z",
      "room_temperatures_c":{"0.1":20.0},
      "supply_temperature_c":30.0, "return_temperature_c":26.0,
      "valves_open":{"0.1":true,"0.2":false,"1.1":true},
      "heat_pump_electric_power_w":800.0, "pv_power_w":300.0})";
  ASSERT_EQ(Call("POST", kH + "/measurements", sample).status, 200);
  const auto series =
      Json(Call("GET", kH + "/history?series=delivered_heat_power_w,grid_power_w"))["series"];
  ASSERT_EQ(series["delivered_heat_power_w"].size(), 1u);
  EXPECT_NEAR(series["delivered_heat_power_w"][0][1].get<double>(),
              4182.0 * (0.0906 + 0.0324) * 4.0, 1e-6);
  ASSERT_EQ(series["grid_power_w"].size(), 1u);
  EXPECT_DOUBLE_EQ(series["grid_power_w"][0][1].get<double>(), 500.0);
  const auto names = Json(Call("GET", kH + "/history/series"))["series"];
  EXPECT_NE(std::find(names.begin(), names.end(), "delivered_heat_power_w"), names.end());
}

}  // namespace
}  // namespace heatmpc::testing
