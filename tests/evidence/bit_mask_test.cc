#include "core/evidence/bit_mask.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>

namespace posestream::core {
namespace {

// A random 0/255 image with blobs, so that outlines have interior pixels.
cv::Mat RandomMask(cv::Size size, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat image = cv::Mat::zeros(size, CV_8U);
  for (int i = 0; i < 12; ++i) {
    const int x = static_cast<int>(rng() % size.width);
    const int y = static_cast<int>(rng() % size.height);
    const int w = 1 + static_cast<int>(rng() % 90);
    const int h = 1 + static_cast<int>(rng() % 40);
    image(cv::Rect(x, y, w, h) & cv::Rect(cv::Point(), size)).setTo(255);
  }
  return image;
}

// The outline by its definition: a set pixel with a 4-neighbour that is not
// set or lies outside the image.
cv::Mat OutlineByDefinition(const cv::Mat& mask) {
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8U);
  const auto set = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows &&
           mask.at<uint8_t>(y, x) != 0;
  };
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (set(x, y) &&
          !(set(x - 1, y) && set(x + 1, y) && set(x, y - 1) && set(x, y + 1))) {
        out.at<uint8_t>(y, x) = 255;
      }
    }
  }
  return out;
}

TEST(BitMaskTest, RoundTripsAnImageAndCountsIt) {
  for (const cv::Size size :
       {cv::Size(160, 120), cv::Size(64, 3), cv::Size(65, 7), cv::Size(1, 1)}) {
    const cv::Mat image = RandomMask(size, 3);
    const BitMask mask = BitMask::FromMat(image);
    EXPECT_EQ(cv::norm(mask.ToMat(), image, cv::NORM_INF), 0) << size;
    EXPECT_EQ(mask.Count(), cv::countNonZero(image)) << size;
  }
}

TEST(BitMaskTest, SpansSetExactlyTheirPixelsAcrossWords) {
  BitMask mask(cv::Size(200, 4));
  mask.SetSpan(0, 0, 0);
  mask.SetSpan(1, 63, 64);
  mask.SetSpan(2, 5, 199);
  mask.SetSpan(3, 64, 127);
  cv::Mat expected = cv::Mat::zeros(4, 200, CV_8U);
  expected.at<uint8_t>(0, 0) = 255;
  expected(cv::Rect(63, 1, 2, 1)).setTo(255);
  expected(cv::Rect(5, 2, 195, 1)).setTo(255);
  expected(cv::Rect(64, 3, 64, 1)).setTo(255);
  EXPECT_EQ(cv::norm(mask.ToMat(), expected, cv::NORM_INF), 0);
  mask.ClearBox(cv::Rect(70, 0, 10, 4));  // clears whole words 1 of every row
  EXPECT_EQ(mask.Count(), 1 + 1 + (64 - 5) + (200 - 128));
}

TEST(BitMaskTest, OutlineMatchesItsDefinitionAtWordAndImageEdges) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    const cv::Size size(seed % 2 ? 160 : 130, 50);
    const cv::Mat image = RandomMask(size, seed);
    const BitMask mask = BitMask::FromMat(image);
    BitMask outline(size);
    MarkOutline(mask, cv::Rect(cv::Point(), size), &outline);
    EXPECT_EQ(
        cv::norm(outline.ToMat(), OutlineByDefinition(image), cv::NORM_INF), 0)
        << "seed " << seed;
  }
}

}  // namespace
}  // namespace posestream::core
