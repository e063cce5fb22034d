#ifndef POSESTREAM_CORE_SORTING_NETWORK_H_
#define POSESTREAM_CORE_SORTING_NETWORK_H_

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace posestream::core {

// Batcher's odd-even merge sort as a fixed list of compare-exchanges: for the
// renderer's 16 points per part it costs no mispredicted branch, where a
// comparison sort mispredicts about every other comparison.
class SortingNetwork {
 public:
  // A network for up to `n` keys (it sorts the next power of two; Sort pads).
  explicit SortingNetwork(int n);
  int capacity() const { return capacity_; }
  // Sorts keys[0..n) ascending, n <= capacity(); `scratch` holds capacity()
  // keys.
  void Sort(uint64_t* keys, int n, uint64_t* scratch) const;

 private:
  int capacity_ = 1;
  std::vector<std::pair<uint16_t, uint16_t>> pairs_;  // (low, high) positions
};

// A 64-bit key whose unsigned order is the points' order by x, then y (the
// order Andrew's monotone chain needs), and its inverse. -0 is keyed as +0,
// since the two compare equal as floats.
uint64_t PointKey(const cv::Point2f& p);
cv::Point2f PointOfKey(uint64_t key);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SORTING_NETWORK_H_
