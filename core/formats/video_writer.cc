#include "core/formats/video_writer.h"

#include "absl/strings/str_cat.h"

namespace posestream::core {

absl::StatusOr<std::unique_ptr<cv::VideoWriter>> OpenMjpegWriter(
    const std::string& path, double fps, cv::Size size, int fallback_quality) {
  const int fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  try {
    auto writer = std::make_unique<cv::VideoWriter>(path, cv::CAP_FFMPEG,
                                                    fourcc, fps, size, true);
    if (writer->isOpened()) return writer;
    writer = std::make_unique<cv::VideoWriter>(path, cv::CAP_OPENCV_MJPEG,
                                               fourcc, fps, size, true);
    if (writer->isOpened()) {
      writer->set(cv::VIDEOWRITER_PROP_QUALITY, fallback_quality);
      return writer;
    }
  } catch (const cv::Exception& e) {
    return absl::UnavailableError(
        absl::StrCat(path, ": cannot write video: ", e.what()));
  }
  return absl::UnavailableError(
      absl::StrCat(path, ": cannot open a video writer"));
}

}  // namespace posestream::core
