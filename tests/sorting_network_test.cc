#include "core/sorting_network.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace posestream::core {
namespace {

TEST(SortingNetworkTest, SortsLikeStdSortForEverySizeUpToItsCapacity) {
  std::mt19937_64 rng(5);
  for (const int capacity : {1, 2, 3, 8, 16, 24, 32, 512}) {
    const SortingNetwork network(capacity);
    ASSERT_GE(network.capacity(), capacity);
    std::vector<uint64_t> scratch(network.capacity());
    for (int n = 0; n <= capacity; n = n < 40 ? n + 1 : n * 2) {
      for (int trial = 0; trial < 50; ++trial) {
        std::vector<uint64_t> keys(n);
        // Few distinct values too, so that ties are sorted.
        for (uint64_t& k : keys) k = trial % 2 ? rng() : rng() % 4;
        std::vector<uint64_t> expected = keys;
        std::sort(expected.begin(), expected.end());
        network.Sort(keys.data(), n, scratch.data());
        ASSERT_EQ(keys, expected) << "capacity " << capacity << ", n " << n;
      }
    }
  }
}

TEST(SortingNetworkTest, PointKeysOrderByXThenYAndRoundTrip) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> coordinate(-700.0f, 700.0f);
  std::vector<cv::Point2f> points;
  for (int i = 0; i < 2000; ++i) {
    // Repeated x values, so that y decides.
    points.emplace_back(std::round(coordinate(rng) / 50) * 50, coordinate(rng));
  }
  points.emplace_back(-0.0f, 1.0f);
  points.emplace_back(0.0f, -1.0f);
  points.emplace_back(std::numeric_limits<float>::denorm_min(), 0.0f);
  for (const cv::Point2f& p : points) {
    const cv::Point2f back = PointOfKey(PointKey(p));
    EXPECT_EQ(back.x, p.x);
    EXPECT_EQ(back.y, p.y);
  }
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const cv::Point2f& a = points[i];
    const cv::Point2f& b = points[i + 1];
    const bool before = a.x < b.x || (a.x == b.x && a.y < b.y);
    const bool after = b.x < a.x || (b.x == a.x && b.y < a.y);
    EXPECT_EQ(PointKey(a) < PointKey(b), before) << a << " " << b;
    EXPECT_EQ(PointKey(b) < PointKey(a), after) << a << " " << b;
  }
}

}  // namespace
}  // namespace posestream::core
