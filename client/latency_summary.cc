#include "client/latency_summary.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace posestream::client {

LatencySummary LatencySummary::Of(std::vector<double> ms) {
  LatencySummary s;
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  auto rank = [&ms](double p) {
    const std::size_t k = static_cast<std::size_t>(std::ceil(p * ms.size()));
    return ms[std::min(ms.size() - 1, k == 0 ? 0 : k - 1)];
  };
  s.p50 = rank(0.50);
  s.p90 = rank(0.90);
  s.p99 = rank(0.99);
  s.max = ms.back();
  return s;
}

std::string LatencySummary::Json() const {
  return absl::StrFormat(
      "{\"p50\": %.3f, \"p90\": %.3f, \"p99\": %.3f, \"max\": %.3f}", p50, p90,
      p99, max);
}

}  // namespace posestream::client
