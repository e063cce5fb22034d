#ifndef POSESTREAM_CLIENT_JPEG_FRAMES_H_
#define POSESTREAM_CLIENT_JPEG_FRAMES_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace posestream::client {

// A video's frames as JPEG, for streaming. MJPG videos give their own
// compressed frames untouched; any other video is decoded and encoded at
// `quality`.
struct JpegFrames {
  std::vector<int64_t> indices;  // 0-based video frame indices
  std::vector<std::string> jpeg;
  double fps = 60;
};

// Frames first..last (inclusive; last < 0 for the end), at most max_frames.
absl::StatusOr<JpegFrames> ReadJpegFrames(const std::string& video,
                                          int64_t first, int64_t last,
                                          int quality = 90);

// Decodes every frame (8-bit BGR) the way the server does (libturbojpeg).
absl::StatusOr<std::vector<cv::Mat>> DecodeJpegFrames(const JpegFrames& frames,
                                                      int reduction = 1);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_JPEG_FRAMES_H_
