#include "core/forecast/price_forecaster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "core/common/time.h"
#include "core/signals/reference_schedule.h"

namespace heatmpc {
namespace {

constexpr int64_t kHourS = 3600;
constexpr int64_t kWeekS = 7 * kSecondsPerDay;
// A point holds at most this long: a longer distance to the next point is missing data.
constexpr int64_t kMaxHoldS = kHourS;
// Means over a window sample it this often: exact for hourly and quarter-hourly prices.
constexpr int64_t kMeanSampleS = 900;
// Validation stops listing after this many problems, so a broken file of 10,000 rows
// gives a readable message.
constexpr size_t kMaxProblems = 10;

// The price in force at t, or nullopt when t is outside the history or in a gap.
std::optional<double> PriceAt(const std::vector<PricePoint>& history, int64_t known_until_s,
                              int64_t t) {
  if (t < history.front().time_s || t >= known_until_s) return std::nullopt;
  auto upper = std::upper_bound(history.begin(), history.end(), t,
                                [](int64_t v, const PricePoint& p) { return v < p.time_s; });
  auto point = std::prev(upper);
  const int64_t held_until_s =
      upper == history.end() ? known_until_s : std::min(upper->time_s, point->time_s + kMaxHoldS);
  if (t >= held_until_s) return std::nullopt;
  return point->price_dkk_per_kwh;
}

// Mean of the known prices over [from_s, to_s), or nullopt when none is known.
std::optional<double> MeanOver(const std::vector<PricePoint>& history, int64_t known_until_s,
                               int64_t from_s, int64_t to_s) {
  double sum = 0.0;
  int64_t count = 0;
  for (int64_t t = std::max(from_s, history.front().time_s); t < to_s; t += kMeanSampleS) {
    if (std::optional<double> p = PriceAt(history, known_until_s, t)) {
      sum += *p;
      ++count;
    }
  }
  if (count == 0) return std::nullopt;
  return sum / static_cast<double>(count);
}

FieldProblems ValidateInputs(const std::vector<PricePoint>& history,
                             const std::vector<int64_t>& times_s) {
  FieldProblems problems;
  auto add = [&](std::string path, std::string message) {
    if (problems.size() < kMaxProblems) problems.push_back({std::move(path), std::move(message)});
  };
  if (history.empty()) add("history", "is empty: a forecast needs at least one known price");
  for (size_t i = 0; i < history.size(); ++i) {
    const std::string at = "history/" + std::to_string(i);
    if (i > 0 && history[i].time_s <= history[i - 1].time_s) {
      add(at + "/time_s", "is not after the previous point's (history must be strictly ascending)");
    }
    if (!std::isfinite(history[i].price_dkk_per_kwh))
      add(at + "/price_dkk_per_kwh", "is not finite");
  }
  for (size_t j = 0; j < times_s.size(); ++j) {
    const std::string at = "times_s/" + std::to_string(j);
    if (j > 0 && times_s[j] <= times_s[j - 1]) {
      add(at, "is not after the previous time (times must be strictly ascending)");
    }
    if (!history.empty() && times_s[j] < history.front().time_s) {
      add(at, "is before the history's first point " + FormatTime(history.front().time_s));
    }
  }
  return problems;
}

// The value of the latest known day at t's local time of day (1, 2, ... days back).
std::optional<double> LastDayValue(const std::vector<PricePoint>& history, int64_t known_until_s,
                                   int64_t t) {
  for (int64_t back = 1;; ++back) {
    const int64_t ref = ShiftCopenhagenDays(t, -back);
    if (ref < history.front().time_s) return std::nullopt;
    if (std::optional<double> p = PriceAt(history, known_until_s, ref)) return p;
  }
}

}  // namespace

FieldProblems PriceForecasterOptions::Validate() const {
  FieldProblems problems;
  if (profile_weeks < 1 || profile_weeks > 52) {
    problems.push_back({"profile_weeks", "must be in [1, 52]"});
  }
  if (recent_level_s < kHourS || recent_level_s > kWeekS) {
    problems.push_back({"recent_level_s", "must be in [3600, 604800]"});
  }
  if (band_s < kHourS) problems.push_back({"band_s", "must be >= 3600"});
  if (band_weights.empty()) problems.push_back({"band_weights", "needs at least one band"});
  for (size_t b = 0; b < band_weights.size(); ++b) {
    const PriceBlendWeights& w = band_weights[b];
    if (!std::isfinite(w.last_day_shape) || !std::isfinite(w.weekly_shape) ||
        !std::isfinite(w.level_reversion)) {
      problems.push_back({"band_weights/" + std::to_string(b), "has a weight that is not finite"});
    }
  }
  return problems;
}

int64_t KnownUntilS(const std::vector<PricePoint>& history) {
  const int64_t spacing_s =
      history.size() >= 2 ? history.back().time_s - history[history.size() - 2].time_s : kHourS;
  return history.back().time_s + std::min(spacing_s, kMaxHoldS);
}

StatusOr<std::vector<PriceForecastTerms>> PriceForecastTermsAt(
    const std::vector<PricePoint>& history, const std::vector<int64_t>& times_s,
    const PriceForecasterOptions& options) {
  FieldProblems problems = options.Validate();
  for (FieldProblem& p : ValidateInputs(history, times_s)) problems.push_back(std::move(p));
  if (!problems.empty()) return ProblemsStatus("price forecast", problems);

  const int64_t known_until_s = KnownUntilS(history);
  const double last_price = history.back().price_dkk_per_kwh;
  const double recent =
      MeanOver(history, known_until_s, known_until_s - options.recent_level_s, known_until_s)
          .value_or(last_price);
  const std::optional<double> weeks_mean = MeanOver(
      history, known_until_s, known_until_s - options.profile_weeks * kWeekS, known_until_s);

  std::vector<PriceForecastTerms> out;
  out.reserve(times_s.size());
  for (int64_t t : times_s) {
    PriceForecastTerms terms;
    terms.lead_s = t - known_until_s;
    if (std::optional<double> known = PriceAt(history, known_until_s, t)) {
      terms.known = true;
      terms.known_dkk_per_kwh = *known;
    }
    terms.recent_level_dkk_per_kwh = recent;
    terms.last_day_dkk_per_kwh = LastDayValue(history, known_until_s, t).value_or(last_price);
    double sum = 0.0;
    int weeks = 0;
    for (int j = 1; j <= options.profile_weeks; ++j) {
      if (std::optional<double> p =
              PriceAt(history, known_until_s, ShiftCopenhagenDays(t, -7 * j))) {
        sum += *p;
        ++weeks;
      }
    }
    // Without a week of history the weekly terms say nothing: P = D, M = R.
    const bool profile = weeks > 0 && weeks_mean.has_value();
    terms.weekly_profile_dkk_per_kwh = profile ? sum / weeks : terms.last_day_dkk_per_kwh;
    terms.weeks_mean_dkk_per_kwh = profile ? *weeks_mean : recent;
    out.push_back(terms);
  }
  return out;
}

double BlendPrice(const PriceForecastTerms& terms, const PriceForecasterOptions& options) {
  if (terms.known) return terms.known_dkk_per_kwh;
  const int64_t last = static_cast<int64_t>(options.band_weights.size()) - 1;
  const int64_t band = std::clamp<int64_t>(terms.lead_s / options.band_s, 0, last);
  const PriceBlendWeights& w = options.band_weights[band];
  const double r = terms.recent_level_dkk_per_kwh;
  return r + w.last_day_shape * (terms.last_day_dkk_per_kwh - r) +
         w.weekly_shape * (terms.weekly_profile_dkk_per_kwh - terms.weeks_mean_dkk_per_kwh) +
         w.level_reversion * (terms.weeks_mean_dkk_per_kwh - r);
}

StatusOr<std::vector<double>> ForecastPrices(const std::vector<PricePoint>& history,
                                             const std::vector<int64_t>& times_s,
                                             const PriceForecasterOptions& options) {
  StatusOr<std::vector<PriceForecastTerms>> terms = PriceForecastTermsAt(history, times_s, options);
  if (!terms.ok()) return terms.status();
  std::vector<double> out;
  out.reserve(terms->size());
  for (const PriceForecastTerms& t : *terms) out.push_back(BlendPrice(t, options));
  return out;
}

StatusOr<std::vector<PriceBlendWeights>> FitPriceBlendWeights(
    const std::vector<PriceForecastTerms>& terms, const std::vector<double>& actual_dkk_per_kwh,
    const PriceForecasterOptions& options) {
  FieldProblems problems = options.Validate();
  if (terms.size() != actual_dkk_per_kwh.size()) {
    problems.push_back({"actual_dkk_per_kwh", "needs one price per set of terms"});
  }
  if (!problems.empty()) return ProblemsStatus("price blend fit", problems);
  // Normal equations of y - R = a x1 + b x2 + c x3 per band: [A | rhs], 3 x 4.
  const size_t bands = options.band_weights.size();
  using Normal = std::array<std::array<double, 4>, 3>;
  std::vector<Normal> normal(bands, Normal{});
  std::vector<int64_t> counts(bands, 0);
  for (size_t k = 0; k < terms.size(); ++k) {
    const PriceForecastTerms& t = terms[k];
    if (t.known || !std::isfinite(actual_dkk_per_kwh[k])) continue;
    const size_t band = static_cast<size_t>(
        std::clamp<int64_t>(t.lead_s / options.band_s, 0, static_cast<int64_t>(bands) - 1));
    const double r = t.recent_level_dkk_per_kwh;
    const std::array<double, 4> x = {t.last_day_dkk_per_kwh - r,
                                     t.weekly_profile_dkk_per_kwh - t.weeks_mean_dkk_per_kwh,
                                     t.weeks_mean_dkk_per_kwh - r, actual_dkk_per_kwh[k] - r};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 4; ++j) normal[band][i][j] += x[i] * x[j];
    }
    ++counts[band];
  }
  std::vector<PriceBlendWeights> out;
  for (size_t b = 0; b < bands; ++b) {
    auto& m = normal[b];
    const double scale = std::max({m[0][0], m[1][1], m[2][2], 1e-300});
    // Gaussian elimination with partial pivoting.
    bool singular = counts[b] < 3;
    for (int i = 0; i < 3 && !singular; ++i) {
      int pivot = i;
      for (int r = i + 1; r < 3; ++r) {
        if (std::abs(m[r][i]) > std::abs(m[pivot][i])) pivot = r;
      }
      std::swap(m[i], m[pivot]);
      if (std::abs(m[i][i]) < 1e-12 * scale) {
        singular = true;
        break;
      }
      for (int r = 0; r < 3; ++r) {
        if (r == i) continue;
        const double f = m[r][i] / m[i][i];
        for (int c = i; c < 4; ++c) m[r][c] -= f * m[i][c];
      }
    }
    if (singular) {
      return FailedPrecondition("price blend fit: lead band " + std::to_string(b) + " has " +
                                std::to_string(counts[b]) +
                                " samples whose terms do not determine three weights")
          .WithField("band_weights/" + std::to_string(b));
    }
    out.push_back({m[0][3] / m[0][0], m[1][3] / m[1][1], m[2][3] / m[2][2]});
  }
  return out;
}

StatusOr<std::vector<double>> SameHourYesterdayPrices(const std::vector<PricePoint>& history,
                                                      const std::vector<int64_t>& times_s) {
  if (FieldProblems problems = ValidateInputs(history, times_s); !problems.empty()) {
    return ProblemsStatus("same hour yesterday", problems);
  }
  const int64_t known_until_s = KnownUntilS(history);
  std::vector<double> out;
  out.reserve(times_s.size());
  for (int64_t t : times_s) {
    int64_t earlier = t;
    while (earlier >= known_until_s) earlier -= kSecondsPerDay;
    out.push_back(
        PriceAt(history, known_until_s, earlier).value_or(history.back().price_dkk_per_kwh));
  }
  return out;
}

StatusOr<std::vector<double>> SameHourLastWeekPrices(const std::vector<PricePoint>& history,
                                                     const std::vector<int64_t>& times_s) {
  if (FieldProblems problems = ValidateInputs(history, times_s); !problems.empty()) {
    return ProblemsStatus("same hour last week", problems);
  }
  const int64_t known_until_s = KnownUntilS(history);
  std::vector<double> out;
  out.reserve(times_s.size());
  for (int64_t t : times_s) {
    std::optional<double> value = PriceAt(history, known_until_s, t);
    for (int64_t back = 7; !value; back += 7) {
      const int64_t ref = ShiftCopenhagenDays(t, -back);
      if (ref < history.front().time_s) break;
      value = PriceAt(history, known_until_s, ref);
    }
    out.push_back(value.value_or(history.back().price_dkk_per_kwh));
  }
  return out;
}

}  // namespace heatmpc
