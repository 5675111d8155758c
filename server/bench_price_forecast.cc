// heatmpc bench price-forecast: how well core/forecast/price_forecaster.h forecasts the
// day-ahead prices past the published day, against the two naive methods, on the real
// DK1/DK2 prices under data/ (docs/prices.md).
//
// Every local day D at 13:00 (Europe/Copenhagen) the day-ahead prices of D + 1 have just
// been published, so the known prices end at local midnight starting D + 2. The forecast
// covers the 48 hours after that midnight (D + 2 and D + 3); its lead is counted from the
// end of the known prices, in 12-hour bands. The blend weights are fitted on the training
// months (DK2 2020-2022) and every number reported as held out comes from 2024, which
// nothing was fitted on. A day counts only when the 14 days of prices before its known end
// and the 48 hours after it are all in the data, so every method sees the same days.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/common/time.h"
#include "core/forecast/price_forecaster.h"
#include "core/io/time_series_files.h"
#include "core/signals/reference_schedule.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/resources.h"

namespace heatmpc::cli {

namespace {

constexpr int64_t kHourS = 3600;
constexpr int kLeadHours = 48;
constexpr int kBandHours = 12;
constexpr int kBands = kLeadHours / kBandHours;
constexpr int kIssueLocalHour = 13;
constexpr int kMethods = 3;
const char* const kMethodNames[kMethods] = {"forecaster", "same_hour_yesterday",
                                            "same_hour_last_week"};
// What the data under data/ holds (data/README.md, sections 3 and 4).
struct PriceFile {
  const char* path;  // under the data folder
  std::vector<std::string> areas;
};
const PriceFile kPriceFiles[] = {
    {"prices-dk2-2020-2022/Elspotprices_DK2_winters_2020-2022.csv", {"DK2"}},
    {"prices-dk1-dk2-2024/Elspotprices_DK1_DK2_2024_winter.csv", {"DK1", "DK2"}},
};
const char* const kAreas[] = {"DK1", "DK2"};

constexpr const char* kDataLimits =
    "Issue 29 asks for at least two years of DK1 and DK2 history; the repository holds 14 "
    "winter months of DK2 (Oct 2020-Mar 2021, Dec 2021-Feb 2022, Jan-Feb and Oct-Dec 2024) "
    "and 5 of DK1 (Jan-Feb and Oct-Dec 2024). So the weights are fitted on DK2 alone (9 "
    "months, the 2021-22 price crisis among them), DK1 has no training month, nothing covers "
    "April-September, and each held-out month is one sample of one winter.";

struct BenchPriceForecastOptions {
  std::string data_dir;
  long long min_history_days = 14;
  bool json = false;
};

// Training months: everything before 2023 (DK2 only). Held out: 2024, both areas.
bool IsTrainingYear(int year) { return year <= 2022; }

struct LocalDate {
  int year = 0, month = 0, day = 0;
};
LocalDate CopenhagenDate(int64_t utc_s) {
  const UtcDateTime t = UtcFromUnixSeconds(utc_s + CopenhagenUtcOffsetS(utc_s));
  return {t.year, t.month, t.day};
}
// UTC instant of a Copenhagen wall-clock time on a civil day (not in a DST change hour).
int64_t CopenhagenToUtc(int64_t local_day, int hour) {
  const int64_t local_s = local_day * kSecondsPerDay + hour * kHourS;
  const int64_t summer = local_s - 7200;
  return CopenhagenUtcOffsetS(summer) == 7200 ? summer : local_s - 3600;
}
std::string MonthName(const LocalDate& d) {
  char text[16];
  std::snprintf(text, sizeof text, "%04d-%02d", d.year, d.month);
  return text;
}

struct Errors {
  double abs_sum[kMethods] = {0, 0, 0};
  long long hours = 0;
  long long issues = 0;
  double Mae(int m) const { return hours > 0 ? abs_sum[m] / static_cast<double>(hours) : NAN; }
};

// One simulated issue: the terms of the forecaster and the naive forecasts for 48 hours.
struct Issue {
  std::string area, month;
  bool training = false;
  std::vector<PriceForecastTerms> terms;
  std::vector<double> actual, yesterday, last_week;
};

// Whether prices hold every hour of [from_s, to_s) (the data are hourly).
bool Complete(const std::vector<PricePoint>& prices, int64_t from_s, int64_t to_s) {
  auto by_time = [](const PricePoint& p, int64_t t) { return p.time_s < t; };
  auto first = std::lower_bound(prices.begin(), prices.end(), from_s, by_time);
  auto end = std::lower_bound(prices.begin(), prices.end(), to_s, by_time);
  return first != prices.end() && first->time_s == from_s &&
         end - first == (to_s - from_s) / kHourS;
}

std::string Fixed(double v, const char* format = "%.4f") {
  if (!std::isfinite(v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

int RunBenchPriceForecast(const BenchPriceForecastOptions& o) {
  const std::string data_dir = o.data_dir.empty() ? ScenarioDataDir() : o.data_dir;
  std::map<std::string, std::vector<PricePoint>> by_area;
  for (const PriceFile& file : kPriceFiles) {
    for (const std::string& area : file.areas) {
      StatusOr<std::vector<PricePoint>> read = ReadElspotPrices(data_dir + "/" + file.path, area);
      if (!read.ok()) {
        std::fprintf(stderr, "heatmpc bench price-forecast: %s\n", read.status().message().c_str());
        return 1;
      }
      std::vector<PricePoint>& all = by_area[area];
      all.insert(all.end(), read->begin(), read->end());
    }
  }
  std::map<std::string, std::vector<std::string>> months_of_area;
  std::vector<Issue> issues;
  long long skipped = 0;
  const int64_t history_s = o.min_history_days * kSecondsPerDay;
  for (const char* area : kAreas) {
    std::vector<PricePoint>& prices = by_area[area];
    std::sort(prices.begin(), prices.end(),
              [](const PricePoint& a, const PricePoint& b) { return a.time_s < b.time_s; });
    for (const PricePoint& p : prices) {
      const std::string m = MonthName(CopenhagenDate(p.time_s));
      std::vector<std::string>& months = months_of_area[area];
      if (months.empty() || months.back() != m) months.push_back(m);
    }
    const int64_t first_day =
        FloorToMultiple(prices.front().time_s + CopenhagenUtcOffsetS(prices.front().time_s),
                        kSecondsPerDay) /
        kSecondsPerDay;
    const int64_t last_day =
        FloorToMultiple(prices.back().time_s + CopenhagenUtcOffsetS(prices.back().time_s),
                        kSecondsPerDay) /
        kSecondsPerDay;
    for (int64_t day = first_day; day <= last_day; ++day) {
      const int64_t issue_s = CopenhagenToUtc(day, kIssueLocalHour);
      const int64_t known_until_s = CopenhagenToUtc(day + 2, 0);
      const int64_t end_s = known_until_s + kLeadHours * kHourS;
      // Only days whose history and outcome are in the data (no gap straddled).
      if (!Complete(prices, known_until_s - history_s, end_s)) {
        const std::vector<std::string>& months = months_of_area[area];
        if (std::find(months.begin(), months.end(), MonthName(CopenhagenDate(issue_s))) !=
            months.end()) {
          ++skipped;  // a day of a month in the data
        }
        continue;
      }
      auto cut = std::lower_bound(prices.begin(), prices.end(), known_until_s,
                                  [](const PricePoint& p, int64_t t) { return p.time_s < t; });
      const std::vector<PricePoint> history(prices.begin(), cut);
      Issue issue;
      issue.area = area;
      const LocalDate date = CopenhagenDate(issue_s);
      issue.month = MonthName(date);
      issue.training = IsTrainingYear(date.year);
      std::vector<int64_t> times_s;
      for (int k = 0; k < kLeadHours; ++k) {
        times_s.push_back(known_until_s + k * kHourS);
        issue.actual.push_back((cut + k)->price_dkk_per_kwh);
      }
      StatusOr<std::vector<PriceForecastTerms>> terms = PriceForecastTermsAt(history, times_s);
      StatusOr<std::vector<double>> yesterday = SameHourYesterdayPrices(history, times_s);
      StatusOr<std::vector<double>> week = SameHourLastWeekPrices(history, times_s);
      if (!terms.ok() || !yesterday.ok() || !week.ok()) {
        const Status& s =
            !terms.ok() ? terms.status() : (!yesterday.ok() ? yesterday.status() : week.status());
        std::fprintf(stderr, "heatmpc bench price-forecast: %s\n", s.message().c_str());
        return 1;
      }
      issue.terms = std::move(*terms);
      issue.yesterday = std::move(*yesterday);
      issue.last_week = std::move(*week);
      issues.push_back(std::move(issue));
    }
  }

  // Fit on the training issues only.
  std::vector<PriceForecastTerms> train_terms;
  std::vector<double> train_actual;
  for (const Issue& issue : issues) {
    if (!issue.training) continue;
    train_terms.insert(train_terms.end(), issue.terms.begin(), issue.terms.end());
    train_actual.insert(train_actual.end(), issue.actual.begin(), issue.actual.end());
  }
  const PriceForecasterOptions defaults;
  StatusOr<std::vector<PriceBlendWeights>> fitted =
      FitPriceBlendWeights(train_terms, train_actual, defaults);
  if (!fitted.ok()) {
    std::fprintf(stderr, "heatmpc bench price-forecast: %s\n", fitted.status().message().c_str());
    return 1;
  }
  PriceForecasterOptions options = defaults;
  options.band_weights = *fitted;
  double weight_difference = 0.0;
  for (size_t b = 0; b < fitted->size(); ++b) {
    const PriceBlendWeights &f = (*fitted)[b], &d = defaults.band_weights[b];
    weight_difference = std::max({weight_difference, std::abs(f.last_day_shape - d.last_day_shape),
                                  std::abs(f.weekly_shape - d.weekly_shape),
                                  std::abs(f.level_reversion - d.level_reversion)});
  }
  // The defaults are the fit rounded to 3 decimals.
  const bool defaults_match_fit = weight_difference <= 0.0005 + 1e-9;

  // [training][area][band] and held-out [area][month][band].
  std::map<std::string, Errors> totals;
  auto key = [](bool training, const std::string& area, const std::string& month, int band) {
    return std::string(training ? "train" : "heldout") + "|" + area + "|" + month + "|" +
           std::to_string(band);
  };
  for (const Issue& issue : issues) {
    for (int band = 0; band < kBands; ++band) {
      for (const std::string& month : {std::string("all"), issue.month}) {
        Errors& e = totals[key(issue.training, issue.area, month, band)];
        ++e.issues;
        for (int k = band * kBandHours; k < (band + 1) * kBandHours; ++k) {
          const double forecasts[kMethods] = {BlendPrice(issue.terms[k], options),
                                              issue.yesterday[k], issue.last_week[k]};
          for (int m = 0; m < kMethods; ++m)
            e.abs_sum[m] += std::abs(forecasts[m] - issue.actual[k]);
          ++e.hours;
        }
      }
    }
  }
  auto months_where = [&](const std::string& area, bool training) {
    std::vector<std::string> out;
    for (const std::string& m : months_of_area[area]) {
      if (IsTrainingYear(std::stoi(m.substr(0, 4))) == training) out.push_back(m);
    }
    return out;
  };

  if (o.json) {
    std::string j =
        "{\"issue_local_time\": \"13:00\", \"lead_from\": \"the end of the published "
        "prices (local midnight after the day after the issue day)\", ";
    j += "\"min_history_days\": " + std::to_string(o.min_history_days) + ", ";
    j += "\"issues\": " + std::to_string(issues.size()) +
         ", \"days_skipped_for_missing_data\": " + std::to_string(skipped) + ", ";
    for (bool training : {true, false}) {
      j += training ? "\"train_months\": {" : "\"heldout_months\": {";
      bool first_area = true;
      for (const char* area : kAreas) {
        if (!first_area) j += ", ";
        first_area = false;
        j += "\"" + std::string(area) + "\": [";
        const std::vector<std::string> months = months_where(area, training);
        for (size_t i = 0; i < months.size(); ++i) j += (i ? ", \"" : "\"") + months[i] + "\"";
        j += "]";
      }
      j += "}, ";
    }
    j += "\"weights\": [";
    for (size_t b = 0; b < fitted->size(); ++b) {
      const PriceBlendWeights& w = (*fitted)[b];
      j += (b ? ", " : "") + std::string("{\"band_h\": [") + std::to_string(b * kBandHours) + ", " +
           std::to_string((b + 1) * kBandHours) +
           "], \"last_day_shape\": " + Fixed(w.last_day_shape) +
           ", \"weekly_shape\": " + Fixed(w.weekly_shape) +
           ", \"level_reversion\": " + Fixed(w.level_reversion) + "}";
    }
    j += std::string("], \"default_weights_match_fit\": ") +
         (defaults_match_fit ? "true" : "false") + ", \"results\": [";
    bool first = true;
    for (const auto& [k, e] : totals) {
      const size_t a = k.find('|'), b = k.find('|', a + 1), c = k.find('|', b + 1);
      const int band = std::stoi(k.substr(c + 1));
      j += first ? "" : ", ";
      first = false;
      j += "{\"split\": \"" + k.substr(0, a) + "\", \"area\": \"" + k.substr(a + 1, b - a - 1) +
           "\", \"month\": \"" + k.substr(b + 1, c - b - 1) + "\", \"band_h\": [" +
           std::to_string(band * kBandHours) + ", " + std::to_string((band + 1) * kBandHours) +
           "], \"issues\": " + std::to_string(e.issues) +
           ", \"hours\": " + std::to_string(e.hours) + ", \"mae_dkk_per_kwh\": {";
      for (int m = 0; m < kMethods; ++m) {
        j += std::string(m ? ", " : "") + "\"" + kMethodNames[m] + "\": " + Fixed(e.Mae(m));
      }
      j += "}}";
    }
    j += "], \"data_limits\": \"" + std::string(kDataLimits) + "\"}";
    std::printf("%s\n", j.c_str());
    return 0;
  }

  std::printf(
      "Day-ahead prices past the published day: a forecast issued at 13:00 Copenhagen time "
      "every day,\nlead from the end of the published prices (local midnight after the next "
      "day), 48 h.\n%zu issue days (%lld skipped: fewer than %lld days of history or a gap).\n\n",
      issues.size(), skipped, o.min_history_days);
  for (const char* area : kAreas) {
    auto list = [](const std::vector<std::string>& months) {
      std::string s;
      for (const std::string& m : months) s += (s.empty() ? "" : " ") + m;
      return s.empty() ? std::string("(none)") : s;
    };
    std::printf("%s train months:    %s\n%s held-out months: %s\n", area,
                list(months_where(area, true)).c_str(), area,
                list(months_where(area, false)).c_str());
  }
  std::printf(
      "\nWeights fitted on the train months (a last-day shape, b weekly shape, c level "
      "reversion;\n%s):\n",
      defaults_match_fit ? "the PriceForecasterOptions defaults are these, rounded"
                         : "DIFFERENT from the PriceForecasterOptions defaults");
  for (size_t b = 0; b < fitted->size(); ++b) {
    std::printf("  %2zu-%2zu h  a %.3f  b %.3f  c %.3f\n", b * kBandHours, (b + 1) * kBandHours,
                (*fitted)[b].last_day_shape, (*fitted)[b].weekly_shape,
                (*fitted)[b].level_reversion);
  }
  auto table = [&](bool training, const std::string& month_filter, const char* title) {
    std::printf("\n%s\n", title);
    std::printf(
        "area  month    lead h  issues  MAE DKK/kWh: forecaster  yesterday  last week"
        "  forecaster/yesterday  forecaster/last week\n");
    for (const auto& [k, e] : totals) {
      const size_t a = k.find('|'), b = k.find('|', a + 1), c = k.find('|', b + 1);
      if ((k.substr(0, a) == "train") != training) continue;
      const std::string month = k.substr(b + 1, c - b - 1);
      if ((month == "all") != (month_filter == "all")) continue;
      const int band = std::stoi(k.substr(c + 1));
      std::printf(
          "%-4s  %-7s  %2d-%-2d   %6lld               %.4f     %.4f     %.4f"
          "                  %.3f                 %.3f\n",
          k.substr(a + 1, b - a - 1).c_str(), month.c_str(), band * kBandHours,
          (band + 1) * kBandHours, e.issues, e.Mae(0), e.Mae(1), e.Mae(2), e.Mae(0) / e.Mae(1),
          e.Mae(0) / e.Mae(2));
    }
  };
  table(false, "all", "Held out (2024, nothing fitted on it):");
  table(false, "month", "Held out, by month of the issue day:");
  table(true, "all", "Train months (in sample: the weights were fitted here):");
  std::printf("\nData limits: %s\n", kDataLimits);
  return 0;
}

}  // namespace

void AddBenchPriceForecast(CLI::App* bench, CommandRun* run) {
  auto o = std::make_shared<BenchPriceForecastOptions>();
  CLI::App* c = bench->add_subcommand(
      "price-forecast",
      "day-ahead prices past the published day: the forecaster against same hour yesterday "
      "and same hour last week, mean absolute error by lead band on held-out months "
      "(docs/prices.md)");
  c->add_option("--data-dir", o->data_dir,
                "data folder with the price files (default <share>/data, data/README.md)")
      ->check(CLI::ExistingDirectory);
  c->add_option("--min-history-days", o->min_history_days,
                "days of prices a forecast day needs before the known end")
      ->check(CLI::Range(1LL, 60LL))
      ->capture_default_str();
  c->add_flag("--json", o->json, "JSON output");
  c->callback([o, run] { *run = [o] { return RunBenchPriceForecast(*o); }; });
}

}  // namespace heatmpc::cli
