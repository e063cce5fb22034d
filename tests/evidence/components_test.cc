#include "core/evidence/components.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace posestream::core {
namespace {

// Blobs, lines and speckle at `density`, as a foreground mask looks.
cv::Mat RandomMask(cv::Size size, double density, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(density);
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (on(rng)) m.at<uint8_t>(y, x) = 255;
  for (int i = 0; i < 4 && density > 0; ++i) {
    const cv::Point c(static_cast<int>(rng() % size.width),
                      static_cast<int>(rng() % size.height));
    cv::ellipse(
        m, c,
        {1 + static_cast<int>(rng() % 20), 1 + static_cast<int>(rng() % 40)}, 0,
        0, 360, cv::Scalar(255), -1);
  }
  return m;
}

void ExpectSame(const cv::Mat& a, const cv::Mat& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.type(), b.type());
  EXPECT_EQ(cv::countNonZero(a != b), 0);
}

TEST(ComponentsTest, AreOpenCvsLabelsAndStatsExactly) {
  uint32_t seed = 0;
  for (const cv::Size size :
       {cv::Size(1, 1), cv::Size(1, 7), cv::Size(7, 1), cv::Size(3, 3),
        cv::Size(114, 164), cv::Size(200, 50)}) {
    for (const double density : {0.0, 0.01, 0.3, 1.0}) {
      const cv::Mat mask = RandomMask(size, density, ++seed);
      SCOPED_TRACE(testing::Message() << size << " density " << density);
      cv::Mat labels, stats, centroids;
      const int n = cv::connectedComponentsWithStats(mask, labels, stats,
                                                     centroids, 8, CV_32S);
      const Components c = LabelComponents(mask);
      ASSERT_EQ(c.count, n);
      ExpectSame(c.labels, labels);
      ASSERT_EQ(c.stats.size(), stats.size());
      for (int i = 0; i < n; ++i) {
        // A background without pixels has no box (OpenCV leaves junk there).
        const int columns = stats.at<int>(i, cv::CC_STAT_AREA) > 0 ? 5 : 1;
        for (int k = 5 - columns; k < 5; ++k)
          EXPECT_EQ(c.stats.at<int>(i, k), stats.at<int>(i, k))
              << "label " << i << " stat " << k;
      }
    }
  }
}

TEST(ComponentsTest, GivesEachComponentItsBoxAndArea) {
  cv::Mat mask = cv::Mat::zeros(6, 8, CV_8U);
  mask(cv::Rect(1, 1, 3, 2)).setTo(255);  // 6 px
  mask.at<uint8_t>(4, 6) = 255;           // 1 px, not touching
  mask.at<uint8_t>(3, 4) = 255;           // diagonal to the first: joins it
  const Components c = LabelComponents(mask);
  ASSERT_EQ(c.count, 3);
  const int first = c.labels.at<int>(1, 1);
  EXPECT_EQ(c.stats.at<int>(first, cv::CC_STAT_LEFT), 1);
  EXPECT_EQ(c.stats.at<int>(first, cv::CC_STAT_TOP), 1);
  EXPECT_EQ(c.stats.at<int>(first, cv::CC_STAT_WIDTH), 4);
  EXPECT_EQ(c.stats.at<int>(first, cv::CC_STAT_HEIGHT), 3);
  EXPECT_EQ(c.stats.at<int>(first, cv::CC_STAT_AREA), 7);
  EXPECT_EQ(c.stats.at<int>(c.labels.at<int>(4, 6), cv::CC_STAT_AREA), 1);
}

}  // namespace
}  // namespace posestream::core
