// OpenAPI paths of the home-automation routes (api/handlers_automation.h).
#include "api/handlers_automation.h"

namespace heatmpc::api {
namespace {

using nlohmann::json;

json Error(const std::string& description) {
  return {
      {"description", description},
      {"content", {{"application/json", {{"schema", {{"$ref", "#/components/schemas/Error"}}}}}}}};
}

json Number(const std::string& description) {
  return {{"type", "number"}, {"description", description}};
}

json SourcesSchema() {
  json prices = {
      {"type", "object"},
      {"properties",
       {{"enabled",
         {{"type", "boolean"}, {"description", "fetch day-ahead prices (default false)"}}},
        {"provider", {{"type", "string"}, {"enum", {"energi_data_service"}}}},
        {"area", {{"type", "string"}, {"enum", {"DK1", "DK2"}}}},
        {"refresh_interval_s", Number("between successful fetches, 300-86400 (default 3600)")}}}};
  json weather = {
      {"type", "object"},
      {"properties",
       {{"enabled", {{"type", "boolean"}, {"description", "fetch the weather (default false)"}}},
        {"provider", {{"type", "string"}, {"enum", {"open_meteo"}}}},
        {"latitude_deg", Number("-90..90")},
        {"longitude_deg", Number("-180..180")},
        {"refresh_interval_s", Number("300-86400 (default 3600)")}}}};
  json tariffs = {
      {"type", "object"},
      {"description",
       "a fetched price (and an uploaded one with uploaded_prices_are_spot) is stored as "
       "(spot + network tariff[season][Danish local hour] + other_dkk_per_kwh) * vat_factor, the "
       "bill's price; other uploaded prices are taken as given. PV sent to the grid earns the "
       "export price of export_rule (docs/prices.md, \"The bill's price\")"},
      {"properties",
       {{"network_tariff_dkk_per_kwh",
         {{"type", "array"},
          {"items", {{"type", "number"}}},
          {"description",
           "24 values by hour of the Danish local day (CET/CEST), or none; with a "
           "summer tariff, the winter one (October to March)"}}},
        {"network_tariff_summer_dkk_per_kwh",
         {{"type", "array"},
          {"items", {{"type", "number"}}},
          {"description", "24 values for April to September (Tarifmodel 3.0), or none"}}},
        {"other_dkk_per_kwh", Number("electricity tax, system tariffs, supplier markup")},
        {"vat_factor", Number("1-2 (1.25 in Denmark)")},
        {"uploaded_prices_are_spot",
         {{"type", "boolean"},
          {"description", "uploaded prices are spot prices and get the tariffs (default false)"}}},
        {"export_rule",
         {{"type", "string"},
          {"enum", {"none", "spot_minus_fee", "fixed"}},
          {"description",
           "what PV sent to the grid earns: nothing (default), the spot price "
           "less export_fee_dkk_per_kwh, or export_price_dkk_per_kwh"}}},
        {"export_fee_dkk_per_kwh", Number("spot_minus_fee: subtracted from the spot price")},
        {"export_price_dkk_per_kwh", Number("fixed: the export price")}}}};
  return {{"type", "object"},
          {"description", "the house file's forecast_sources section (docs/house-file.md)"},
          {"properties", {{"prices", prices}, {"weather", weather}, {"tariffs", tariffs}}}};
}

json FetchStatusSchema() {
  return {{"type", "object"},
          {"nullable", true},
          {"description",
           "the fetcher's last outcome (null: never run). A failed fetch keeps the forecast "
           "stored before it"},
          {"properties",
           {{"ok", {{"type", "boolean"}}},
            {"last_attempt", {{"type", "string"}, {"nullable", true}}},
            {"last_success", {{"type", "string"}, {"nullable", true}}},
            {"next_attempt", {{"type", "string"}, {"nullable", true}}},
            {"last_error", {{"type", "string"}, {"nullable", true}}},
            {"consecutive_failures", {{"type", "integer"}}},
            {"successes_total", {{"type", "integer"}}},
            {"failures_total", {{"type", "integer"}}},
            {"points_stored", {{"type", "integer"}}},
            {"first_point", {{"type", "string"}, {"nullable", true}}},
            {"last_point", {{"type", "string"}, {"nullable", true}}},
            {"resolution_s", {{"type", "integer"}, {"description", "900 for quarter hours"}}},
            {"url", {{"type", "string"}}}}}};
}

}  // namespace

void AddAutomationOpenApi(json* paths) {
  const json house = {{"name", "house"},
                      {"in", "path"},
                      {"required", true},
                      {"schema", {{"type", "string"}}},
                      {"description", "house id, e.g. default"}};
  const json reading = {
      {"type", "object"},
      {"properties",
       {{"origin",
         {{"type", "string"},
          {"enum", {"house_file", "api"}},
          {"description", "api once PUT set them (stored; they then override the house file)"}}},
        {"settings", SourcesSchema()},
        {"status",
         {{"type", "object"},
          {"properties", {{"prices", FetchStatusSchema()}, {"weather", FetchStatusSchema()}}}}}}}};
  const json ok = {{"description", "settings in force and the fetchers' status"},
                   {"content", {{"application/json", {{"schema", reading}}}}}};
  const std::string path = "/api/v1/houses/{house}/forecast-sources";
  (*paths)[path]["get"] = {
      {"summary",
       "the house's forecast fetchers (Energi Data Service day-ahead prices, Open-Meteo weather), "
       "tariffs, and each fetcher's last outcome"},
      {"parameters", json::array({house})},
      {"responses",
       {{"200", ok},
        {"401", Error("missing or wrong bearer token")},
        {"404", Error("unknown house")}}}};
  (*paths)[path]["put"] = {
      {"summary",
       "replace the house's forecast-source settings (stored, in force at once, override the "
       "house file); every field optional with the house file's defaults"},
      {"parameters", json::array({house})},
      {"requestBody",
       {{"required", true}, {"content", {{"application/json", {{"schema", SourcesSchema()}}}}}}},
      {"security", json::array({{{"bearer", json::array()}}})},
      {"responses",
       {{"200", ok},
        {"400", Error("malformed JSON")},
        {"401", Error("missing or wrong bearer token")},
        {"404", Error("unknown house")},
        {"413", Error("body too large")},
        {"415", Error("Content-Type is not application/json")},
        {"422", Error("invalid setting or unknown field; field is the JSON pointer")},
        {"500", Error("storage error")}}}};
  const json mqtt = {{"type", "object"},
                     {"properties",
                      {{"enabled", {{"type", "boolean"}}},
                       {"connected", {{"type", "boolean"}}},
                       {"broker", {{"type", "string"}}},
                       {"connects_total", {{"type", "integer"}}},
                       {"disconnects_total", {{"type", "integer"}}},
                       {"messages_received_total", {{"type", "integer"}}},
                       {"commands_accepted_total", {{"type", "integer"}}},
                       {"commands_rejected_total", {{"type", "integer"}}},
                       {"publishes_total", {{"type", "integer"}}},
                       {"last_connect", {{"type", "string"}, {"nullable", true}}},
                       {"last_error", {{"type", "string"}, {"nullable", true}}}}}};
  (*paths)["/api/v1/automation"]["get"] = {
      {"summary",
       "the MQTT bridge (heatmpc serve --mqtt-host; topics in docs/home-automation.md) and the "
       "forecast fetchers at a glance"},
      {"responses",
       {{"200",
         {{"description", "status"},
          {"content",
           {{"application/json",
             {{"schema",
               {{"type", "object"},
                {"properties",
                 {{"mqtt", mqtt},
                  {"forecast_fetch",
                   {{"type", "object"},
                    {"properties",
                     {{"sources", {{"type", "integer"}}},
                      {"failing", {{"type", "integer"}}},
                      {"failing_sources",
                       {{"type", "array"}, {"items", {{"type", "string"}}}}}}}}}}}}}}}}}}},
        {"401", Error("missing or wrong bearer token (only when a read token is configured)")}}}};
}

}  // namespace heatmpc::api
