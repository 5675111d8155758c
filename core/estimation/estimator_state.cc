#include "core/estimation/estimator_state.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace heatmpc {

bool EstimatorState::operator==(const EstimatorState& other) const {
  if (time_s != other.time_s || corrected != other.corrected) return false;
  if (mean.size() != other.mean.size() || covariance.rows() != other.covariance.rows() ||
      covariance.cols() != other.covariance.cols()) {
    return false;
  }
  // Bitwise comparison, so that restoring is checked exactly (NaN never appears here).
  return std::memcmp(mean.data(), other.mean.data(), sizeof(double) * mean.size()) == 0 &&
         std::memcmp(covariance.data(), other.covariance.data(),
                     sizeof(double) * covariance.size()) == 0;
}

namespace {
void AppendHex(std::string* out, double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, " %a", v);
  *out += buffer;
}
}  // namespace

// Format: "v1 <time_s> <corrected> <n> <mean n values> <covariance n*n values, column major>"
std::string EncodeEstimatorState(const EstimatorState& s) {
  std::string out = "v1 " + std::to_string(s.time_s) + " " + (s.corrected ? "1" : "0") + " " +
                    std::to_string(s.mean.size());
  for (Eigen::Index i = 0; i < s.mean.size(); ++i) AppendHex(&out, s.mean(i));
  for (Eigen::Index i = 0; i < s.covariance.size(); ++i) AppendHex(&out, s.covariance.data()[i]);
  return out;
}

StatusOr<EstimatorState> DecodeEstimatorState(const std::string& text) {
  std::istringstream in(text);
  std::string version;
  long long time_s = 0;
  int corrected = 0;
  long long n = 0;
  if (!(in >> version >> time_s >> corrected >> n) || version != "v1" || n < 0 || n > 10000 ||
      (corrected != 0 && corrected != 1)) {
    return InvalidArgument("estimator state: bad header");
  }
  EstimatorState s;
  s.time_s = time_s;
  s.corrected = corrected == 1;
  s.mean.resize(n);
  s.covariance.resize(n, n);
  auto read = [&in](double* v) {
    std::string token;
    if (!(in >> token)) return false;
    char* end = nullptr;
    *v = std::strtod(token.c_str(), &end);
    return end != token.c_str() && *end == '\0' && std::isfinite(*v);
  };
  for (long long i = 0; i < n; ++i) {
    if (!read(&s.mean(i))) return InvalidArgument("estimator state: bad mean value");
  }
  for (long long i = 0; i < n * n; ++i) {
    if (!read(&s.covariance.data()[i])) {
      return InvalidArgument("estimator state: bad covariance value");
    }
  }
  std::string extra;
  if (in >> extra) return InvalidArgument("estimator state: trailing data");
  return s;
}

}  // namespace heatmpc
