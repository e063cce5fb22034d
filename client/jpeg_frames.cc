#include "client/jpeg_frames.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "absl/strings/str_cat.h"
#include "core/formats/jpeg_decoder.h"

namespace posestream::client {
namespace {

bool LooksLikeJpeg(const cv::Mat& raw) {
  return raw.total() > 4 && raw.data[0] == 0xFF && raw.data[1] == 0xD8 &&
         raw.data[2] == 0xFF;
}

}  // namespace

absl::StatusOr<JpegFrames> ReadJpegFrames(const std::string& video,
                                          int64_t first, int64_t last,
                                          int quality) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(video, ec))
    return absl::NotFoundError(absl::StrCat(video, ": no such video"));
  JpegFrames out;
  try {
    // First try the compressed packets themselves (MJPG AVI: each one is a
    // JPEG).
    cv::VideoCapture raw(video, cv::CAP_FFMPEG);
    if (raw.isOpened() && raw.set(cv::CAP_PROP_FORMAT, -1)) {
      out.fps = raw.get(cv::CAP_PROP_FPS) > 0 ? raw.get(cv::CAP_PROP_FPS) : 60;
      cv::Mat packet;
      bool all_jpeg = true;
      for (int64_t f = 0; raw.read(packet); ++f) {
        if (!LooksLikeJpeg(packet)) {
          all_jpeg = false;
          break;
        }
        if (f < first) continue;
        if (last >= 0 && f > last) break;
        out.indices.push_back(f);
        out.jpeg.emplace_back(reinterpret_cast<const char*>(packet.data),
                              packet.total() * packet.elemSize());
      }
      if (all_jpeg && !out.jpeg.empty()) return out;
    }
    out = JpegFrames{};
    cv::VideoCapture decoded(video, cv::CAP_FFMPEG);
    if (!decoded.isOpened())
      return absl::InvalidArgumentError(
          absl::StrCat(video, ": not a video OpenCV can read"));
    out.fps =
        decoded.get(cv::CAP_PROP_FPS) > 0 ? decoded.get(cv::CAP_PROP_FPS) : 60;
    cv::Mat frame;
    std::vector<uint8_t> buf;
    for (int64_t f = 0; decoded.read(frame); ++f) {
      if (f < first) continue;
      if (last >= 0 && f > last) break;
      cv::imencode(".jpg", frame, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
      out.indices.push_back(f);
      out.jpeg.emplace_back(buf.begin(), buf.end());
    }
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(video, ": ", e.what()));
  }
  if (out.jpeg.empty())
    return absl::InvalidArgumentError(
        absl::StrCat(video, ": no frame in the requested range"));
  return out;
}

absl::StatusOr<std::vector<cv::Mat>> DecodeJpegFrames(
    const JpegFrames& frames, int reduction) {
  core::JpegDecoder decoder({});
  std::vector<cv::Mat> out;
  for (std::size_t i = 0; i < frames.jpeg.size(); ++i) {
    absl::StatusOr<cv::Mat> image = decoder.Decode(frames.jpeg[i], {}, reduction);
    if (!image.ok())
      return absl::InvalidArgumentError(absl::StrCat(
          "frame ", frames.indices[i], ": ", image.status().message()));
    out.push_back(std::move(*image));
  }
  return out;
}

}  // namespace posestream::client
