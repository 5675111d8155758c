#include "core/io/time_series_files.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc {
namespace {

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r' || s[a] == '"')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r' || s[b - 1] == '"')) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> Split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::string current;
  for (char ch : line) {
    if (ch == separator) {
      fields.push_back(Trim(current));
      current.clear();
    } else {
      current += ch;
    }
  }
  fields.push_back(Trim(current));
  return fields;
}

std::optional<double> ParseNumber(std::string text, bool decimal_comma) {
  if (decimal_comma) std::replace(text.begin(), text.end(), ',', '.');
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<int> ParseInt(const std::string& text) {
  int value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

Status LineError(const std::string& path, int line, int column, const std::string& what) {
  return InvalidArgument(path + ":" + std::to_string(line) +
                         (column > 0 ? ", column " + std::to_string(column) : std::string()) +
                         ": " + what);
}

StatusOr<std::vector<std::string>> ReadLines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open " + path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  if (lines.empty()) return InvalidArgument(path + ": file is empty");
  return lines;
}

}  // namespace

std::optional<int64_t> ParseUtcTime(const std::string& raw) {
  const std::string text = Trim(raw);
  if (text.empty()) return std::nullopt;
  if (text.find('-') == std::string::npos || text.front() == '-') {
    // Seconds inside the years 0000-9999, as the date forms: beyond them the cast to
    // int64 would be undefined (1e300) and later arithmetic on times could overflow.
    constexpr double kFirstS = -62167219200.0, kLastS = 253402300799.0;
    if (auto number = ParseNumber(text, false);
        number && std::floor(*number) == *number && *number >= kFirstS && *number <= kLastS) {
      return static_cast<int64_t>(*number);
    }
    return std::nullopt;
  }
  // YYYY-MM-DD[ T]hh:mm[:ss][Z]
  if (text.size() < 16 || text[4] != '-' || text[7] != '-' ||
      (text[10] != ' ' && text[10] != 'T') || text[13] != ':') {
    return std::nullopt;
  }
  std::string rest = text.substr(16);
  if (!rest.empty() && rest.back() == 'Z') rest.pop_back();
  auto year = ParseInt(text.substr(0, 4)), month = ParseInt(text.substr(5, 2)),
       day = ParseInt(text.substr(8, 2)), hour = ParseInt(text.substr(11, 2)),
       minute = ParseInt(text.substr(14, 2));
  std::optional<int> second = 0;
  if (!rest.empty()) {
    if (rest.size() != 3 || rest[0] != ':') return std::nullopt;
    second = ParseInt(rest.substr(1));
  }
  if (!year || !month || !day || !hour || !minute || !second) return std::nullopt;
  if (*month < 1 || *month > 12 || *day < 1 || *day > 31 || *hour > 23 || *minute > 59 ||
      *second > 59 || *hour < 0 || *minute < 0 || *second < 0) {
    return std::nullopt;
  }
  return UnixSecondsFromUtc({*year, *month, *day, *hour, *minute, *second});
}

StatusOr<NamedColumnTable> ReadNamedColumnCsv(const std::string& path,
                                              const std::string& time_column,
                                              const std::vector<std::string>& value_columns,
                                              const CsvDialect& dialect) {
  StatusOr<std::vector<std::string>> lines = ReadLines(path);
  if (!lines.ok()) return lines.status();
  const std::vector<std::string> header = Split((*lines)[0], dialect.separator);
  auto find = [&](const std::string& name) -> int {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int time_index = find(time_column);
  if (time_index < 0) return LineError(path, 1, 0, "no column named '" + time_column + "'");
  std::vector<int> indices;
  for (const std::string& name : value_columns) {
    const int index = find(name);
    if (index < 0) return LineError(path, 1, 0, "no column named '" + name + "'");
    indices.push_back(index);
  }
  NamedColumnTable table;
  table.names = value_columns;
  table.columns.resize(value_columns.size());
  for (size_t row = 1; row < lines->size(); ++row) {
    const std::string& line = (*lines)[row];
    const int line_number = static_cast<int>(row) + 1;
    if (Trim(line).empty()) continue;
    const std::vector<std::string> fields = Split(line, dialect.separator);
    if (fields.size() != header.size()) {
      return LineError(path, line_number, 0,
                       "has " + std::to_string(fields.size()) + " fields, the header has " +
                           std::to_string(header.size()));
    }
    std::optional<int64_t> time = ParseUtcTime(fields[time_index]);
    if (!time) {
      return LineError(path, line_number, time_index + 1,
                       "cannot parse '" + fields[time_index] + "' as a time");
    }
    table.time_s.push_back(*time);
    for (size_t c = 0; c < indices.size(); ++c) {
      const std::string& cell = fields[indices[c]];
      if (cell.empty()) {
        table.columns[c].push_back(std::nullopt);
        continue;
      }
      std::optional<double> value = ParseNumber(cell, dialect.decimal_comma);
      if (!value) {
        return LineError(path, line_number, indices[c] + 1,
                         "cannot parse '" + cell + "' as a number (" + value_columns[c] + ")");
      }
      table.columns[c].push_back(value);
    }
  }
  if (table.time_s.empty()) return InvalidArgument(path + ": no data rows");
  // Sort ascending (EDS exports are descending) and reject duplicates (two rows at one
  // time would make a zero-length gap, and filling it divides by zero).
  std::vector<size_t> order(table.time_s.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return table.time_s[a] < table.time_s[b]; });
  NamedColumnTable sorted;
  sorted.names = table.names;
  sorted.columns.resize(table.columns.size());
  for (size_t k = 1; k < order.size(); ++k) {
    if (table.time_s[order[k]] == table.time_s[order[k - 1]]) {
      return InvalidArgument(path + ": duplicate time " + FormatTime(table.time_s[order[k]]));
    }
  }
  for (size_t i : order) {
    sorted.time_s.push_back(table.time_s[i]);
    for (size_t c = 0; c < table.columns.size(); ++c)
      sorted.columns[c].push_back(table.columns[c][i]);
  }
  return sorted;
}

StatusOr<std::vector<TimeValue>> ReadTimeValueCsv(const std::string& path) {
  StatusOr<std::vector<std::string>> lines = ReadLines(path);
  if (!lines.ok()) return lines.status();
  std::vector<TimeValue> points;
  for (size_t row = 0; row < lines->size(); ++row) {
    const int line_number = static_cast<int>(row) + 1;
    if (Trim((*lines)[row]).empty()) continue;
    const std::vector<std::string> fields = Split((*lines)[row], ',');
    if (fields.size() != 2) {
      return LineError(path, line_number, 0,
                       "expected 2 fields (time,value), found " + std::to_string(fields.size()));
    }
    std::optional<int64_t> time = ParseUtcTime(fields[0]);
    if (!time) {
      if (row == 0) continue;  // a header row such as "time,value"
      return LineError(path, line_number, 1, "cannot parse '" + fields[0] + "' as a time");
    }
    std::optional<double> value = ParseNumber(fields[1], false);
    if (!value) {
      return LineError(path, line_number, 2, "cannot parse '" + fields[1] + "' as a number");
    }
    points.push_back({*time, *value});
  }
  if (points.empty()) return InvalidArgument(path + ": no data rows");
  std::sort(points.begin(), points.end(),
            [](const TimeValue& a, const TimeValue& b) { return a.time_s < b.time_s; });
  for (size_t i = 1; i < points.size(); ++i) {
    if (points[i].time_s == points[i - 1].time_s) {
      return InvalidArgument(path + ": duplicate time " + FormatTime(points[i].time_s));
    }
  }
  return points;
}

StatusOr<std::vector<WeatherPoint>> ReadEpwWeather(const std::string& path, int year) {
  StatusOr<std::vector<std::string>> lines = ReadLines(path);
  if (!lines.ok()) return lines.status();
  const std::vector<std::string> location = Split((*lines)[0], ',');
  if (location.size() < 10 || location[0] != "LOCATION") {
    return LineError(path, 1, 0, "not an EPW file (the first line must be LOCATION,...)");
  }
  std::optional<double> zone_h = ParseNumber(location[8], false);
  if (!zone_h || std::fabs(*zone_h) > 14.0) {
    return LineError(path, 1, 9, "time zone '" + location[8] + "' is not hours from UTC");
  }
  constexpr size_t kHeaderLines = 8;
  if (lines->size() <= kHeaderLines) return InvalidArgument(path + ": no data rows");
  std::vector<WeatherPoint> points;
  for (size_t row = kHeaderLines; row < lines->size(); ++row) {
    const int line_number = static_cast<int>(row) + 1;
    if (Trim((*lines)[row]).empty()) continue;
    const std::vector<std::string> f = Split((*lines)[row], ',');
    if (f.size() < 14) {
      return LineError(path, line_number, 0,
                       "has " + std::to_string(f.size()) + " fields, EPW rows have 35");
    }
    auto month = ParseInt(f[1]), day = ParseInt(f[2]), hour = ParseInt(f[3]);
    if (!month || *month < 1 || *month > 12)
      return LineError(path, line_number, 2, "bad month '" + f[1] + "'");
    if (!day || *day < 1 || *day > 31)
      return LineError(path, line_number, 3, "bad day '" + f[2] + "'");
    if (!hour || *hour < 1 || *hour > 24)
      return LineError(path, line_number, 4, "bad hour '" + f[3] + "' (EPW hours run 1-24)");
    std::optional<double> t_c = ParseNumber(f[6], false);
    if (!t_c || *t_c >= 99.0 || *t_c < -90.0) {
      return LineError(path, line_number, 7,
                       "dry-bulb temperature '" + f[6] + "' missing or invalid");
    }
    std::optional<double> ghi = ParseNumber(f[13], false);
    if (!ghi || *ghi >= 9999.0 || *ghi < 0.0) {
      return LineError(path, line_number, 14,
                       "global horizontal radiation '" + f[13] + "' missing or invalid");
    }
    const int64_t local_start_s =
        UnixSecondsFromUtc({year, *month, *day, 0, 0, 0}) + static_cast<int64_t>(*hour - 1) * 3600;
    const int64_t time_s = local_start_s - static_cast<int64_t>(std::lround(*zone_h * 3600.0));
    points.push_back({time_s, KelvinFromCelsius(*t_c), *ghi});
  }
  std::sort(points.begin(), points.end(),
            [](const WeatherPoint& a, const WeatherPoint& b) { return a.time_s < b.time_s; });
  return points;
}

StatusOr<std::vector<PricePoint>> ReadElspotPrices(const std::string& path,
                                                   const std::string& price_area) {
  StatusOr<std::vector<std::string>> lines = ReadLines(path);
  if (!lines.ok()) return lines.status();
  const std::vector<std::string> header = Split((*lines)[0], ';');
  auto find = [&](const char* name) -> int {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int time_index = find("HourUTC"), area_index = find("PriceArea"),
            price_index = find("SpotPriceDKK");
  if (time_index < 0 || area_index < 0 || price_index < 0) {
    return LineError(path, 1, 0,
                     "not an Elspotprices export: needs ';'-separated columns HourUTC, "
                     "PriceArea and SpotPriceDKK");
  }
  std::map<int64_t, double> by_time;
  for (size_t row = 1; row < lines->size(); ++row) {
    const int line_number = static_cast<int>(row) + 1;
    if (Trim((*lines)[row]).empty()) continue;
    const std::vector<std::string> f = Split((*lines)[row], ';');
    if (f.size() != header.size()) {
      return LineError(path, line_number, 0,
                       "has " + std::to_string(f.size()) + " fields, the header has " +
                           std::to_string(header.size()));
    }
    if (f[area_index] != price_area) continue;
    std::optional<int64_t> time = ParseUtcTime(f[time_index]);
    if (!time) {
      return LineError(path, line_number, time_index + 1,
                       "cannot parse '" + f[time_index] + "' as a time");
    }
    std::optional<double> dkk_per_mwh = ParseNumber(f[price_index], true);
    if (!dkk_per_mwh) {
      return LineError(path, line_number, price_index + 1,
                       "cannot parse '" + f[price_index] + "' as a price (decimal comma)");
    }
    if (!by_time.emplace(*time, *dkk_per_mwh / 1000.0).second) {
      return LineError(path, line_number, time_index + 1,
                       "duplicate hour '" + f[time_index] + "' for " + price_area);
    }
  }
  if (by_time.empty()) return InvalidArgument(path + ": no rows for price area " + price_area);
  std::vector<PricePoint> prices;
  for (const auto& [time_s, price] : by_time) prices.push_back({time_s, price});
  return prices;
}

StatusOr<std::vector<WeatherPoint>> WeatherFromColumns(const NamedColumnTable& table,
                                                       const std::string& temperature_column,
                                                       const std::string& ghi_column,
                                                       int64_t from_s, int64_t to_s,
                                                       double max_gap_hours) {
  int t_index = -1, g_index = -1;
  for (size_t c = 0; c < table.names.size(); ++c) {
    if (table.names[c] == temperature_column) t_index = static_cast<int>(c);
    if (table.names[c] == ghi_column) g_index = static_cast<int>(c);
  }
  if (t_index < 0 || g_index < 0) return InvalidArgument("table lacks the weather columns");
  // Indices of rows inside [from, to].
  std::vector<size_t> rows;
  for (size_t i = 0; i < table.time_s.size(); ++i) {
    if (table.time_s[i] >= from_s && table.time_s[i] <= to_s) rows.push_back(i);
  }
  if (rows.empty()) return OutOfRange("no rows in the requested period");
  auto fill = [&](int column, std::vector<double>* out) -> Status {
    const auto& values = table.columns[column];
    std::vector<std::optional<double>> v;
    for (size_t i : rows) v.push_back(values[i]);
    out->assign(v.size(), 0.0);
    int last = -1;
    for (size_t k = 0; k <= v.size(); ++k) {
      if (k < v.size() && !v[k]) continue;
      // Gap between last (valid or -1) and k (valid or end).
      const int64_t gap_start = last < 0 ? table.time_s[rows[0]] : table.time_s[rows[last]];
      const int64_t gap_end = k < v.size() ? table.time_s[rows[k]] : table.time_s[rows.back()];
      const int missing = static_cast<int>(k) - last - 1;
      if (missing > 0 &&
          (last < 0 || k == v.size() ||
           static_cast<double>(gap_end - gap_start) / 3600.0 > max_gap_hours + 1.0)) {
        return OutOfRange("column " + table.names[column] + ": " + std::to_string(missing) +
                          " missing values from " + FormatTime(table.time_s[rows[last + 1]]) +
                          " cannot be filled (gap longer than " +
                          std::to_string(static_cast<int>(max_gap_hours)) +
                          " h or at the edge of the period)");
      }
      for (int j = last + 1; j < static_cast<int>(k); ++j) {
        const double f = static_cast<double>(table.time_s[rows[j]] - gap_start) /
                         static_cast<double>(gap_end - gap_start);
        (*out)[j] = *v[last] + f * (*v[k] - *v[last]);
      }
      if (k < v.size()) (*out)[k] = *v[k];
      last = static_cast<int>(k);
    }
    return Status::Ok();
  };
  std::vector<double> temperature_c, ghi;
  if (Status s = fill(t_index, &temperature_c); !s.ok()) return s;
  if (Status s = fill(g_index, &ghi); !s.ok()) return s;
  std::vector<WeatherPoint> weather;
  for (size_t k = 0; k < rows.size(); ++k) {
    weather.push_back(
        {table.time_s[rows[k]], KelvinFromCelsius(temperature_c[k]), std::max(0.0, ghi[k])});
  }
  return weather;
}

}  // namespace heatmpc
