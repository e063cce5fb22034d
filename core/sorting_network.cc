#include "core/sorting_network.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

namespace posestream::core {
namespace {

// An unsigned key with the float's order (NaN aside): negative floats have
// their bits flipped, positive ones their sign bit set.
uint32_t FloatKey(float f) {
  const uint32_t bits = std::bit_cast<uint32_t>(f + 0.0f);  // -0 -> +0
  return (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);
}

float KeyFloat(uint32_t key) {
  const uint32_t bits = (key & 0x80000000u) ? (key & 0x7fffffffu) : ~key;
  return std::bit_cast<float>(bits);
}

}  // namespace

SortingNetwork::SortingNetwork(int n) {
  while (capacity_ < n) capacity_ *= 2;
  // Knuth's iterative form of Batcher's odd-even merge sort.
  const int size = capacity_;
  for (int p = 1; p < size; p *= 2) {
    for (int k = p; k >= 1; k /= 2) {
      for (int j = k % p; j + k < size; j += 2 * k) {
        for (int i = 0; i < std::min(k, size - j - k); ++i) {
          if ((i + j) / (2 * p) == (i + j + k) / (2 * p))
            pairs_.emplace_back(static_cast<uint16_t>(i + j),
                                static_cast<uint16_t>(i + j + k));
        }
      }
    }
  }
}

void SortingNetwork::Sort(uint64_t* keys, int n, uint64_t* scratch) const {
  uint64_t* k = keys;
  if (n < capacity_) {  // pad with keys above every point's
    std::memcpy(scratch, keys, n * sizeof(uint64_t));
    std::fill(scratch + n, scratch + capacity_,
              std::numeric_limits<uint64_t>::max());
    k = scratch;
  }
  for (const auto& [lo, hi] : pairs_) {
    const uint64_t a = k[lo], b = k[hi];
    k[lo] = std::min(a, b);
    k[hi] = std::max(a, b);
  }
  if (k != keys) std::memcpy(keys, k, n * sizeof(uint64_t));
}

uint64_t PointKey(const cv::Point2f& p) {
  return (static_cast<uint64_t>(FloatKey(p.x)) << 32) | FloatKey(p.y);
}

cv::Point2f PointOfKey(uint64_t key) {
  return cv::Point2f(KeyFloat(static_cast<uint32_t>(key >> 32)),
                     KeyFloat(static_cast<uint32_t>(key)));
}

}  // namespace posestream::core
