#pragma once
// Day-ahead prices from Energi Data Service (Energinet's open data API,
// https://api.energidataservice.dk): the dataset DayAheadPrices, which since the Nordic
// market's move to 15-minute periods (1 October 2025) has one record per quarter hour
// (TimeUTC, TimeDK, PriceArea, DayAheadPriceDKK, DayAheadPriceEUR; prices per MWh). The
// older hourly dataset Elspotprices (HourUTC, SpotPriceDKK, SpotPriceEUR) parses too.
// Records come back as {"total", "dataset", "records": [...]}; times without a zone, the
// *UTC field in UTC. Points at any spacing are kept as they are: each price holds until
// the next point.
//
// Thread-safety: pure functions.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace heatmpc::cli {

struct SpotPrice {
  int64_t time_s = 0;             // start of the period, UTC
  double spot_dkk_per_kwh = 0.0;  // the exchange's price, without tariffs or VAT
};

// The request path and query for prices of area (DK1/DK2) in [from_s, to_s).
std::string DayAheadPricesPath(const std::string& area, int64_t from_s, int64_t to_s);

// Parses a response body; prices sorted by time, one per period. A record without a DKK
// price falls back to its EUR price at the krone's central rate (7.46038 DKK/EUR, ERM II).
// kMalformed for a body that is not such a response; kNotFound when it holds no price of
// the area.
StatusOr<std::vector<SpotPrice>> ParseDayAheadPrices(const std::string& body,
                                                     const std::string& area);

}  // namespace heatmpc::cli
