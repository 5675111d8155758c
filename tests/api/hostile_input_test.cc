// Every body a hostile or careless client can send to a write endpoint gets a 4xx that
// names the field (or, for bodies that are not JSON at all, where they break), counts no
// internal error, and changes nothing stored: the whole database is compared before and
// after each request.
#include <sqlite3.h>

#include <string>
#include <vector>

#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";

// Every row of every table, as text: equal fingerprints mean nothing was stored.
std::string Fingerprint(const std::filesystem::path& db_path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db_path.string().c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  std::vector<std::string> tables;
  sqlite3_exec(
      db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name",
      [](void* out, int, char** values, char**) {
        static_cast<std::vector<std::string>*>(out)->push_back(values[0]);
        return 0;
      },
      &tables, nullptr);
  std::string text;
  for (const std::string& t : tables) {
    text += "[" + t + "]\n";
    sqlite3_exec(
        db, ("SELECT * FROM " + t + " ORDER BY rowid").c_str(),
        [](void* out, int n, char** values, char**) {
          auto* s = static_cast<std::string*>(out);
          for (int i = 0; i < n; ++i) *s += (values[i] ? values[i] : "NULL") + std::string("|");
          *s += "\n";
          return 0;
        },
        &text, nullptr);
  }
  sqlite3_close(db);
  return text;
}

std::string Nested(int depth) {
  std::string open, close;
  for (int i = 0; i < depth; ++i) {
    open += "{\"a\":";
    close += "}";
  }
  return open + "1" + close;
}

// Bodies that are wrong for every endpoint.
std::vector<std::string> GenericHostileBodies() {
  return {
      "",
      "   ",
      "null",
      "true",
      "42",
      "\"a string\"",
      "[]",
      "[1, 2, 3]",
      "[{}]",
      "{",
      "{\"time\":",
      "{\"a\": NaN}",
      "{\"a\": Infinity}",
      "{\"a\": -Infinity}",
      "NaN",
      "1e400",
      "{\"a\": 1e400}",
      "{\"a\": -1e400}",
      "{\"\xff\xfe\": 1}",
      "{\"time\": \"2021-01-04T06:15:00Z\", \"x\": \"\xc3\x28\"}",
      "{\"a\": \"\xed\xa0\x80\"}",  // an encoded surrogate: not UTF-8
      "{\"a\": \"\\ud800\"}",       // a lone surrogate escape
      "{\"time\": \"2021-01-04T06:15:00Z\", \"time\": \"2021-01-04T07:15:00Z\"}",
      "{\"rooms\": {\"0.1\": 20, \"0.1\": 22}}",
      Nested(40),
      "{\"a\": [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]}",
      "{\"unknown_field\": 1}",
      "{\"time\": 1609740900}",
      "{\"time\": null}",
      "{\"time\": [\"2021-01-04T06:15:00Z\"]}",
      "{\"time\": \"0000-01-01T00:00:00Z\"}",
      "{\"time\": \"1999-12-31T23:59:59Z\"}",
      "{\"time\": \"9999-12-31T23:59:59Z\"}",
      "{\"time\": \"2021-02-29T00:00:00Z\"}",
      "{\"time\": \"2021-01-01T24:00:00Z\"}",
      "{\"time\": \"2021-01-04T06:15:60Z\"}",
      "{\"time\": \"2021-01-04T06:15:00+25:00\"}",
      "{\"time\": \"2021-01-04T06:15:00\"}",
      "{\"time\": \"" + std::string(50000, '9') + "\"}",
  };
}

// Bodies that are wrong for one endpoint in particular.
std::vector<std::string> MeasurementBodies() {
  const std::string t = "\"time\": \"2021-01-04T06:15:00Z\"";
  return {
      "{" + t + ", \"room_temperatures_c\": []}",
      // A number as a string ("21", as Home Assistant sends states) is a value; text
      // around it is not (docs/home-automation.md).
      "{" + t + ", \"room_temperatures_c\": {\"0.1\": \"21 C\"}}",
      "{" + t + ", \"room_temperatures_c\": {\"0.1\": \" 21\"}}",
      "{" + t + ", \"room_temperatures_c\": {\"0.1\": \"1e999\"}}",
      "{" + t + ", \"room_temperatures_c\": {\"0.1\": 1e308}}",
      "{" + t + ", \"room_temperatures_c\": {\"0.1\": -1e308}}",
      "{" + t + ", \"room_temperatures_c\": {\"9.9\": 21}}",
      "{" + t + ", \"room_temperatures_c\": {\"\": 21}}",
      "{" + t + ", \"room_temperatures_c\": {\"0.1\": {\"v\": 21}}}",
      "{" + t + ", \"valves_open\": {\"0.1\": \"yes\"}}",
      "{" + t + ", \"valves_open\": {\"0.1\": 1}}",
      "{" + t + ", \"outdoor_temperature_c\": 1000}",
      "{" + t + ", \"solar_irradiance_w_m2\": -1}",
      "{" + t + ", \"heat_pump_electric_power_w\": 1e12}",
      "{" + t + ", \"pv_power_w\": true}",
      "{\"samples\": {}}",
      "{\"samples\": []}",
      "{\"samples\": [1]}",
      "{\"samples\": [{" + t + "}], \"time\": \"2021-01-04T06:15:00Z\"}",
      "{\"samples\": [{" + t + "}, {" + t + "}, {" + t + "}, {" + t + "}, {" + t + "}, {" + t +
          "}]}",  // six: the fixture's limit is five
  };
}

std::vector<std::string> ReferenceBodies() {
  return {
      "{\"rooms\": []}",
      "{\"rooms\": \"0.1\"}",
      "{\"rooms\": {\"0.1\": 99}}",
      "{\"rooms\": {\"0.1\": -5}}",
      "{\"rooms\": {\"0.1\": null}}",
      "{\"rooms\": {\"9.9\": 21}}",
      "{\"rooms\": {\"0.1\": 21}, \"extra\": 1}",
      "{\"rooms\": {\"0.1\": 21, \"0.2\": 1e400}}",
  };
}

std::vector<std::string> ForecastBodies() {
  return {
      "{\"points\": {}}",
      "{\"points\": []}",
      "{\"points\": [1]}",
      "{\"points\": [{\"time\": \"2021-01-04T00:00:00Z\"}]}",
      "{\"points\": [{\"time\": \"2021-01-04T01:00:00Z\", \"price_dkk_per_kwh\": 1, "
      "\"outdoor_temperature_c\": 1, \"pv_power_w\": 1}, {\"time\": "
      "\"2021-01-04T00:00:00Z\", \"price_dkk_per_kwh\": 1, \"outdoor_temperature_c\": 1, "
      "\"pv_power_w\": 1}]}",
      "{\"points\": [{\"time\": \"2021-01-04T00:00:00Z\", \"price_dkk_per_kwh\": 1e300, "
      "\"outdoor_temperature_c\": 1e300, \"pv_power_w\": -1}]}",
      "{\"issued_at\": 5, \"points\": []}",
  };
}

// Issue 16, item 11: schedules and away overrides.
std::vector<std::string> ScheduleBodies() {
  return {
      R"({"rooms": {"9.9": []}})",
      R"({"rooms": {"0.1": {}}})",
      R"({"rooms": {"0.1": [{"days": ["mon"], "time": "6:30", "reference_c": 21}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon"], "time": "24:00", "reference_c": 21}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon"], "time": "06:60", "reference_c": 21}]}})",
      R"({"rooms": {"0.1": [{"days": ["monday"], "time": "06:30", "reference_c": 21}]}})",
      R"({"rooms": {"0.1": [{"days": [], "time": "06:30", "reference_c": 21}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon", "mon"], "time": "06:30", "reference_c": 21}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon"], "time": "06:30", "reference_c": 29}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon"], "time": "06:30", "reference_c": "21"}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon"], "time": "06:30"}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon"], "time": "06:30", "reference_c": 21, "x": 1}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon", "tue"], "time": "06:30", "reference_c": 21},
                            {"days": ["tue"], "time": "06:30", "reference_c": 19}]}})",
      R"({"rooms": {"0.1": [{"days": ["mon"], "time": "06:30", "reference_c": 21}], "0.2": 5}})",
      R"({"room": {}})",
  };
}
std::vector<std::string> AwayBodies() {
  return {
      R"({"until": "2021-01-09T00:00:00Z"})",
      R"({"reference_c": 17})",
      R"({"until": "tomorrow", "reference_c": 17})",
      R"({"until": "2021-01-09T00:00:00Z", "reference_c": 10})",
      R"({"until": "2021-01-03T00:00:00Z", "reference_c": 17})",
      R"({"until": "2021-01-09T00:00:00Z", "reference_c": 17, "rooms": []})",
      R"({"until": "2021-01-09T00:00:00Z", "reference_c": 17, "rooms": ["9.9"]})",
      R"({"until": "2021-01-09T00:00:00Z", "reference_c": 17, "rooms": ["0.1", "0.1"]})",
      R"({"until": "2021-01-09T00:00:00Z", "reference_c": 17, "rooms": "0.1"})",
      R"({"until": "2021-01-09T00:00:00Z", "reference_c": 17, "why": "holiday"})",
  };
}

struct Endpoint {
  std::string method, path;
  std::vector<std::string> specific;
};

class HostileInput : public ApiFixture {
 protected:
  void SetUp() override {
    ApiFixture::SetUp();
    // Some history, so "nothing changed" compares against something.
    ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
    ASSERT_EQ(Call("PUT", kH + "/references", R"({"rooms":{"0.1":21.5}})").status, 200);
  }

  // Sends body; expects a 4xx error with a code and a field (or, for a body that is not
  // JSON at all, a message saying where), and nothing stored.
  void ExpectRefused(const std::string& method, const std::string& path, const std::string& body) {
    const std::string before = Fingerprint(dir_ / "db.sqlite");
    const api::Response r = Call(method, path, body);
    const std::string what = method + " " + path + " " + body.substr(0, 120);
    EXPECT_GE(r.status, 400) << what << " -> " << r.body;
    EXPECT_LT(r.status, 500) << what << " -> " << r.body;
    const nlohmann::json j = nlohmann::json::parse(r.body, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "the error is not JSON: " << r.body;
    ASSERT_TRUE(j.contains("error")) << r.body;
    const nlohmann::json& e = j["error"];
    EXPECT_TRUE(e["code"].is_string() && !e["code"].get<std::string>().empty()) << r.body;
    EXPECT_TRUE(e["message"].is_string()) << r.body;
    if (r.status == 422 || r.status == 413) {
      // A field, or the body as a whole ("the body must be ...", "a body with ...").
      const std::string message = e["message"].get<std::string>();
      EXPECT_TRUE(e["field"].is_string() || message.find("body") != std::string::npos)
          << "a 422/413 names its field: " << what << " -> " << r.body;
    } else if (r.status == 400) {
      // Not JSON at all: the message says where it breaks (or what the key is).
      const std::string message = e["message"].get<std::string>();
      EXPECT_TRUE(e["field"].is_string() || message.find("byte") != std::string::npos ||
                  message.find("line") != std::string::npos ||
                  message.find("the body") != std::string::npos)
          << "a 400 says where: " << what << " -> " << r.body;
    }
    EXPECT_EQ(Fingerprint(dir_ / "db.sqlite"), before) << "stored something: " << what;
  }
};

TEST_F(HostileInput, EveryWriteEndpointRefusesEveryHostileBodyAndStoresNothing) {
  const std::vector<Endpoint> endpoints = {
      {"POST", kH + "/measurements", MeasurementBodies()},
      {"PUT", kH + "/references", ReferenceBodies()},
      {"PUT", kH + "/schedule", ScheduleBodies()},
      {"PUT", kH + "/away", AwayBodies()},
      {"PUT", kH + "/forecasts/weather", ForecastBodies()},
      {"PUT", kH + "/forecasts/prices", ForecastBodies()},
      {"PUT", kH + "/forecasts/pv", ForecastBodies()},
      {"POST", kH + "/control/step", {"{\"time\": \"2021-01-03T00:00:00Z\"}"}},
      {"POST", "/api/v1/houses", {"{\"id\": \"x\"}", "{\"id\": \"my house\"}", "{\"id\": 5}"}},
  };
  int sent = 0;
  for (const Endpoint& e : endpoints) {
    for (const std::string& body : GenericHostileBodies()) {
      // A body of only a valid time is a valid step request; it is not hostile there.
      if (e.path.ends_with("/control/step") && body == "{\"time\": \"2021-02-29T00:00:00Z\"}") {
        continue;
      }
      ExpectRefused(e.method, e.path, body);
      ++sent;
    }
    for (const std::string& body : e.specific) {
      ExpectRefused(e.method, e.path, body);
      ++sent;
    }
  }
  EXPECT_GT(sent, 250);
  // No request above counted as an internal error.
  const std::string metrics = Call("GET", "/metrics").body;
  EXPECT_EQ(metrics.find("status=\"5"), std::string::npos) << metrics;
}

TEST_F(HostileInput, DuplicateKeysAreRefusedNamingTheKey) {
  api::Response r = Call("POST", kH + "/measurements",
                         R"({"time":"2021-01-04T06:15:00Z","time":"2021-01-04T07:15:00Z"})");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(Json(r)["error"]["code"], "duplicate_key");
  EXPECT_EQ(Json(r)["error"]["field"], "/time");
  r = Call("PUT", kH + "/references", R"({"rooms":{"0.1":20,"0.2":21,"0.1":22}})");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(Json(r)["error"]["field"], "/rooms/0.1");
  r = Call("POST", kH + "/measurements",
           R"({"samples":[{"time":"2021-01-04T06:15:00Z"},)"
           R"({"time":"2021-01-04T06:30:00Z","room_temperatures_c":{"0.3":20,"0.3":21}}]})");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(Json(r)["error"]["field"], "/samples/1/room_temperatures_c/0.3");
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.1"], 21.5) << "nothing stored";
}

TEST_F(HostileInput, AHouseIdWithASpaceSaysWhatIsWrongWithIt) {
  const api::Response r = Call("POST", "/api/v1/houses", R"({"id":"my house"})");
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(Json(r)["error"]["field"], "/id");
  EXPECT_NE(Json(r)["error"]["message"].get<std::string>().find("id 'my house' is not allowed"),
            std::string::npos)
      << r.body;
}

TEST_F(HostileInput, InvalidUtf8IsTheClientsFaultNotAnInternalError) {
  const api::Response r = Call("PUT", kH + "/references", "{\"rooms\":{\"\xff\xfe\":21}}");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(Json(r)["error"]["code"], "invalid_utf8");
  EXPECT_NE(Json(r)["error"]["message"].get<std::string>().find("byte 11"), std::string::npos)
      << r.body;
}

// A real house (no --replay) whose server clock is 2023-11-14, with no history yet.
class StrictClock : public ApiFixture {
 protected:
  void SetUp() override {
    accept_past_data_ = false;
    ApiFixture::SetUp();
  }
};

TEST_F(StrictClock, TimesBeforeAnyPlausibleOperationAreRefused) {
  for (const char* t : {"0000-01-01T00:00:00Z", "1999-12-31T23:59:59Z", "2021-01-04T06:15:00Z"}) {
    const api::Response r =
        Call("POST", "/api/v1/houses/default/measurements",
             std::string(R"({"time":")") + t + R"(","room_temperatures_c":{"0.1":20}})");
    EXPECT_EQ(r.status, 422) << t;
    EXPECT_EQ(Json(r)["error"]["code"], "time_too_early") << t;
    EXPECT_EQ(Json(r)["error"]["field"], "/time");
  }
  // Within the retention window of the server's clock: accepted, and it steps.
  const api::Response ok =
      Call("POST", "/api/v1/houses/default/measurements", Sample(kNowS - 3600, 20.0));
  EXPECT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(Json(ok)["control_steps_run"], 1);
}

}  // namespace
}  // namespace heatmpc::testing
