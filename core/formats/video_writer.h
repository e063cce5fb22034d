#ifndef POSESTREAM_CORE_FORMATS_VIDEO_WRITER_H_
#define POSESTREAM_CORE_FORMATS_VIDEO_WRITER_H_

#include <memory>
#include <opencv2/videoio.hpp>
#include <string>

#include "absl/status/statusor.h"

namespace posestream::core {

// An MJPG AVI writer. FFmpeg's encoder is preferred: OpenCV's built-in one
// leaves the last entropy-coded segment of each frame short, which decoders
// report as corrupt. `fallback_quality` (1..100) applies only to the built-in
// encoder.
absl::StatusOr<std::unique_ptr<cv::VideoWriter>> OpenMjpegWriter(
    const std::string& path, double fps, cv::Size size,
    int fallback_quality = 90);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_FORMATS_VIDEO_WRITER_H_
