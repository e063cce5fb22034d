#include "core/tracking/kld_sampling.h"

#include <gtest/gtest.h>

#include <array>

namespace posestream::core {
namespace {

TEST(KldSamplingTest, SampleCountFollowsTheChiSquareQuantile) {
  // Fox's bound is (chi-square quantile of k - 1 degrees of freedom at
  // 1 - delta) / (2 epsilon); the quantiles below are from tables.
  const double z99 = 2.326;  // delta 0.01
  EXPECT_NEAR(KldSampleCount(10, 0.05, z99), 21.666 / 0.1, 3);
  EXPECT_NEAR(KldSampleCount(50, 0.05, z99), 74.919 / 0.1, 5);
  EXPECT_NEAR(KldSampleCount(101, 0.1, z99), 135.807 / 0.2, 5);
  EXPECT_EQ(KldSampleCount(1, 0.05, z99), 1);
  EXPECT_EQ(KldSampleCount(0, 0.05, z99), 1);
}

TEST(KldSamplingTest, MoreBinsOrATighterBoundNeedMoreSamples) {
  int previous = 0;
  for (int k = 2; k < 400; k += 7) {
    const int n = KldSampleCount(k, 0.05, 2.326);
    EXPECT_GT(n, previous) << k;
    previous = n;
  }
  EXPECT_GT(KldSampleCount(20, 0.02, 2.326), KldSampleCount(20, 0.05, 2.326));
}

TEST(KldSamplingTest, CountsDistinctCells) {
  OccupiedBins bins;
  EXPECT_EQ(bins.Count(), 0);
  const std::array<int64_t, 3> a{1, 2, 3}, b{1, 2, 4}, c{-1, 2, 3};
  bins.Add(a);
  bins.Add(b);
  bins.Add(a);
  bins.Add(c);
  EXPECT_EQ(bins.Count(), 3);
  bins.Clear();
  bins.Add(b);
  EXPECT_EQ(bins.Count(), 1);
}

}  // namespace
}  // namespace posestream::core
