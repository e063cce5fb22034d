#include "core/evidence/chamfer_distance.h"

#include <gtest/gtest.h>

#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

namespace posestream::core {
namespace {

// Edge pixels (255) scattered at `density`, plus a few short lines, as Canny
// leaves them.
cv::Mat RandomEdges(cv::Size size, double density, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution edge(density);
  cv::Mat e = cv::Mat::zeros(size, CV_8U);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (edge(rng)) e.at<uint8_t>(y, x) = 255;
  for (int i = 0; i < 3 && density > 0; ++i) {
    const cv::Point a(static_cast<int>(rng() % size.width),
                      static_cast<int>(rng() % size.height));
    const cv::Point b(static_cast<int>(rng() % size.width),
                      static_cast<int>(rng() % size.height));
    cv::line(e, a, b, cv::Scalar(255));
  }
  return e;
}

// What the evidence computed before: OpenCV's transform of the non-edges,
// scaled and truncated.
cv::Mat ByOpenCv(const cv::Mat& edges, float scale, float limit) {
  cv::Mat d;
  cv::distanceTransform(edges == 0, d, cv::DIST_L2, cv::DIST_MASK_5);
  d *= scale;
  cv::min(d, limit, d);
  return d;
}

void ExpectSameBits(const cv::Mat& a, const cv::Mat& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.type(), CV_32F);
  ASSERT_EQ(b.type(), CV_32F);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      ASSERT_EQ(a.at<float>(y, x), b.at<float>(y, x)) << "at " << x << "," << y;
}

TEST(ChamferDistanceTest, IsOpenCvsFiveByFiveMaskBitForBit) {
  const float no_limit = std::numeric_limits<float>::max();
  uint32_t seed = 1;
  for (const cv::Size size :
       {cv::Size(1, 1), cv::Size(1, 9), cv::Size(9, 1), cv::Size(2, 2),
        cv::Size(3, 7), cv::Size(80, 155), cv::Size(157, 61)}) {
    for (const double density : {0.0, 0.002, 0.02, 0.2}) {
      const cv::Mat edges = RandomEdges(size, density, ++seed);
      SCOPED_TRACE(testing::Message() << size << " density " << density);
      ExpectSameBits(ChamferDistance(edges, 1, no_limit),
                     ByOpenCv(edges, 1, no_limit));
      // As the evidence uses it: grid px to frame px, truncated at tau.
      ExpectSameBits(ChamferDistance(edges, 2, 15), ByOpenCv(edges, 2, 15));
    }
  }
}

TEST(ChamferDistanceTest, MeasuresTheMasksSteps) {
  cv::Mat edges = cv::Mat::zeros(5, 5, CV_8U);
  edges.at<uint8_t>(2, 2) = 255;
  const cv::Mat d = ChamferDistance(edges, 1, 100);
  EXPECT_EQ(d.at<float>(2, 2), 0);
  EXPECT_NEAR(d.at<float>(2, 3), 1, 1e-4);       // across
  EXPECT_NEAR(d.at<float>(1, 1), 1.4, 1e-4);     // diagonal
  EXPECT_NEAR(d.at<float>(0, 1), 2.1969, 1e-4);  // a knight's move
  EXPECT_NEAR(d.at<float>(0, 0), 2.8, 1e-4);     // two diagonals
}

TEST(ChamferDistanceTest, WithoutEdgesEveryPixelIsAtTheLimit) {
  const cv::Mat d = ChamferDistance(cv::Mat::zeros(4, 6, CV_8U), 2, 15);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) EXPECT_EQ(d.at<float>(y, x), 15);
}

}  // namespace
}  // namespace posestream::core
