#include "core/support/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/synth/synth_random.h"

namespace posestream::core {
namespace {

double Density(double x) { return std::exp(-0.5 * x * x); }
double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

TEST(RandomTest, EveryZigguratLayerHasTheSameArea) {
  const NormalZiggurat& z = Ziggurat();
  const double v = NormalZiggurat::kLayerArea, r = NormalZiggurat::kTailStart;
  // The base layer: the box under f(R) up to R, and the tail beyond.
  const double tail =
      std::sqrt(std::numbers::pi / 2) * std::erfc(r / std::numbers::sqrt2);
  EXPECT_NEAR(r * Density(r) + tail, v, 1e-12);
  EXPECT_DOUBLE_EQ(z.x[0] * Density(r), v);
  for (int i = 1; i < NormalZiggurat::kLayers; ++i) {
    ASSERT_GT(z.x[i], z.x[i + 1]) << i;
    const double top = i + 1 < NormalZiggurat::kLayers ? Density(z.x[i + 1]) : 1;
    EXPECT_NEAR(z.x[i] * (top - Density(z.x[i])), v, 1e-11) << "layer " << i;
  }
  EXPECT_EQ(z.x[NormalZiggurat::kLayers], 0);
}

TEST(RandomTest, NormalHasTheStandardNormalsMomentsCdfAndTails) {
  Rng rng(12345);
  constexpr int kDraws = 2'000'000;
  const std::vector<double> cuts = {-3, -2, -1.5, -1, -0.5, -0.1, 0,
                                    0.1, 0.5, 1, 1.5, 2, 3};
  std::vector<int> below(cuts.size(), 0);
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond_tail_start = 0, beyond_four = 0;
  for (int n = 0; n < kDraws; ++n) {
    const double x = rng.Normal();
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    for (std::size_t c = 0; c < cuts.size(); ++c) below[c] += x < cuts[c];
    beyond_tail_start += std::abs(x) > NormalZiggurat::kTailStart;
    beyond_four += std::abs(x) > 4;
  }
  EXPECT_NEAR(sum / kDraws, 0, 0.004);        // 5.6 standard errors
  EXPECT_NEAR(sum2 / kDraws, 1, 0.006);       // 6 standard errors
  EXPECT_NEAR(sum4 / kDraws, 3, 0.04);        // about 6 standard errors
  for (std::size_t c = 0; c < cuts.size(); ++c) {
    const double p = NormalCdf(cuts[c]);
    const double se = std::sqrt(p * (1 - p) / kDraws);
    EXPECT_NEAR(below[c] / static_cast<double>(kDraws), p, 5 * se)
        << "P(x < " << cuts[c] << ")";
  }
  // The tail comes from its own method: its mass must be right too.
  const auto expect_tail = [&](double t, int count) {
    const double p = 2 * (1 - NormalCdf(t));
    const double mean = p * kDraws, se = std::sqrt(mean);
    EXPECT_NEAR(count, mean, 5 * se) << "P(|x| > " << t << ")";
  };
  expect_tail(NormalZiggurat::kTailStart, beyond_tail_start);
  expect_tail(4, beyond_four);
}

TEST(RandomTest, ASavedStateContinuesTheSameStream) {
  Rng a(99);
  for (int i = 0; i < 1001; ++i) a.Normal();
  Rng b(1);
  b.RestoreState(a.SaveState());
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(a.Normal(), b.Normal());
    ASSERT_EQ(a.Next(), b.Next());
  }
}

TEST(RandomTest, SynthRngKeepsTheBoxMullerNormalsOfEveryDataset) {
  // The datasets' definition: Box-Muller pairs from Rng's uniforms.
  SynthRng synth(7);
  Rng plain(7);
  for (int pair = 0; pair < 1000; ++pair) {
    double u1 = plain.Uniform();
    while (u1 <= 0) u1 = plain.Uniform();
    const double u2 = plain.Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    ASSERT_EQ(synth.Normal(), r * std::cos(2 * std::numbers::pi * u2));
    ASSERT_EQ(synth.Normal(), r * std::sin(2 * std::numbers::pi * u2));
  }
  EXPECT_EQ(synth.Next(), plain.Next());
}

}  // namespace
}  // namespace posestream::core
