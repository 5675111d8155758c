#include "server/automation/fetchers/energi_data_service.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/common/time.h"

namespace heatmpc::cli {
namespace {

using nlohmann::json;

constexpr double kDkkPerEur = 7.46038;

std::string Minute(int64_t time_s) {
  // "2025-10-01T00:00" as the API's start/end take it (with timezone=UTC).
  return FormatTime(time_s).substr(0, 16);
}

std::string UrlEncode(const std::string& text) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == ':') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

const json* NumberField(const json& record, const char* key) {
  auto it = record.find(key);
  if (it == record.end() || !it->is_number()) return nullptr;
  return &*it;
}

}  // namespace

std::string DayAheadPricesPath(const std::string& area, int64_t from_s, int64_t to_s) {
  return "/dataset/DayAheadPrices?start=" + Minute(from_s) + "&end=" + Minute(to_s) +
         "&timezone=UTC&sort=" + UrlEncode("TimeUTC asc") +
         "&filter=" + UrlEncode("{\"PriceArea\":[\"" + area + "\"]}") + "&limit=0";
}

StatusOr<std::vector<SpotPrice>> ParseDayAheadPrices(const std::string& body,
                                                     const std::string& area) {
  json document;
  try {
    document = json::parse(body);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400
    return Malformed(std::string("Energi Data Service answered no JSON: ") + e.what());
  }
  if (!document.is_object() || !document.contains("records") || !document["records"].is_array()) {
    return Malformed("Energi Data Service answered no \"records\" array");
  }
  std::map<int64_t, double> prices;
  for (const json& record : document["records"]) {
    if (!record.is_object()) continue;
    auto area_it = record.find("PriceArea");
    if (area_it == record.end() || !area_it->is_string() || *area_it != area) continue;
    std::string time_text;
    for (const char* key : {"TimeUTC", "HourUTC"}) {
      auto it = record.find(key);
      if (it != record.end() && it->is_string()) time_text = *it;
    }
    if (time_text.empty()) return Malformed("a record has neither TimeUTC nor HourUTC");
    if (time_text.find('Z') == std::string::npos && time_text.find('+') == std::string::npos) {
      time_text += "Z";
    }
    auto time_s = ParseTime(time_text);
    if (!time_s) return Malformed("a record's time is not ISO-8601: " + time_text);
    double per_mwh = NAN;
    if (const json* dkk = NumberField(record, "DayAheadPriceDKK")) {
      per_mwh = dkk->get<double>();
    } else if (const json* dkk_old = NumberField(record, "SpotPriceDKK")) {
      per_mwh = dkk_old->get<double>();
    } else if (const json* eur = NumberField(record, "DayAheadPriceEUR")) {
      per_mwh = eur->get<double>() * kDkkPerEur;
    } else if (const json* eur_old = NumberField(record, "SpotPriceEUR")) {
      per_mwh = eur_old->get<double>() * kDkkPerEur;
    } else {
      continue;  // a period not cleared yet
    }
    if (!std::isfinite(per_mwh)) continue;
    prices[*time_s] = per_mwh / 1000.0;
  }
  if (prices.empty()) return NotFound("no price for area " + area + " in the response");
  std::vector<SpotPrice> out;
  for (const auto& [time_s, price] : prices) out.push_back({time_s, price});
  return out;
}

}  // namespace heatmpc::cli
