#include "core/tracking/kld_sampling.h"

#include <algorithm>
#include <cmath>

namespace posestream::core {

int KldSampleCount(int occupied_bins, double epsilon, double z) {
  if (occupied_bins < 2) return 1;
  // The chi-square quantile by the Wilson-Hilferty approximation, as in Fox.
  const double k1 = occupied_bins - 1;
  const double a = 2.0 / (9.0 * k1);
  const double cube = 1.0 - a + std::sqrt(a) * z;
  const double n = k1 / (2.0 * epsilon) * cube * cube * cube;
  return static_cast<int>(std::min(std::ceil(n), 1e9));
}

void OccupiedBins::Add(std::span<const int64_t> cell) {
  // FNV-1a over the coordinates: two different cells colliding in 64 bits is
  // negligible for the few thousand states of a step.
  uint64_t h = 1469598103934665603ull;
  for (const int64_t c : cell) {
    h ^= static_cast<uint64_t>(c);
    h *= 1099511628211ull;
  }
  keys_.push_back(h);
}

int OccupiedBins::Count() {
  std::sort(keys_.begin(), keys_.end());
  keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
  return static_cast<int>(keys_.size());
}

}  // namespace posestream::core
