#include "core/formats/jpeg_decoder.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace posestream::core {
namespace {

// A smooth test image with some detail, as a JPEG.
std::string TestJpeg(cv::Size size) {
  cv::Mat image(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uint8_t>(x / 3), static_cast<uint8_t>(y / 2),
                    static_cast<uint8_t>((x + y) / 5));
    }
  }
  cv::circle(image, {size.width / 2, size.height / 2}, size.height / 4,
             cv::Scalar(20, 200, 90), -1);
  std::vector<uchar> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 95});
  return std::string(bytes.begin(), bytes.end());
}

TEST(JpegDecoderTest, DecodesReducedCloseToAnAreaAverage) {
  const std::string jpeg = TestJpeg({640, 480});
  const JpegDecoder decoder({});
  absl::StatusOr<cv::Mat> full = decoder.Decode(jpeg, {640, 480});
  ASSERT_TRUE(full.ok()) << full.status();
  for (const int k : {2, 4}) {
    absl::StatusOr<cv::Mat> reduced = decoder.Decode(jpeg, {640, 480}, k);
    ASSERT_TRUE(reduced.ok()) << reduced.status();
    ASSERT_EQ(reduced->size(), cv::Size(640 / k, 480 / k));
    cv::Mat averaged, difference;
    cv::resize(*full, averaged, reduced->size(), 0, 0, cv::INTER_AREA);
    cv::absdiff(*reduced, averaged, difference);
    // The scaled inverse DCT is an average of each k x k block in all but
    // rounding and the blocks' sharpest detail.
    const cv::Scalar mean = cv::mean(difference);
    for (int c = 0; c < 3; ++c) EXPECT_LT(mean[c], 2.0) << "reduction " << k;
  }
}

TEST(JpegDecoderTest, RefusesAReductionItCannotMake) {
  const JpegDecoder decoder({});
  const absl::StatusOr<cv::Mat> three =
      decoder.Decode(TestJpeg({640, 480}), {}, 3);
  EXPECT_EQ(three.status().code(), absl::StatusCode::kInvalidArgument);
  const absl::StatusOr<cv::Mat> odd =
      decoder.Decode(TestJpeg({641, 480}), {}, 2);
  ASSERT_FALSE(odd.ok());
  EXPECT_NE(odd.status().message().find("cannot be reduced by 2"),
            std::string::npos)
      << odd.status();
}

}  // namespace
}  // namespace posestream::core
