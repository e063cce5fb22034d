#include "client/overlay.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/formats/humaneva.h"
#include "core/formats/pose_csv.h"
#include "core/formats/video_writer.h"

namespace posestream::client {

void DrawSkeleton(const core::Camera& camera, const core::Joints& joints,
                  const cv::Scalar& colour, cv::Mat* image) {
  std::array<std::optional<Eigen::Vector2d>, core::kNumJoints> px;
  for (int j = 0; j < core::kNumJoints; ++j)
    px[j] = camera.Project(joints.col(j));
  auto point = [](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x() * 16)),
                     static_cast<int>(std::lround(p.y() * 16)));
  };
  for (int j = 1; j < core::kNumJoints; ++j) {
    const int parent = core::kJointParents[j];
    if (px[j] && px[parent])
      cv::line(*image, point(*px[j]), point(*px[parent]), colour, 2,
               cv::LINE_AA, 4);
  }
  for (int j = 0; j < core::kNumJoints; ++j) {
    if (px[j])
      cv::circle(*image, point(*px[j]), 3 * 16, colour, cv::FILLED, cv::LINE_AA,
                 4);
  }
}

absl::Status OverlayOptions::Validate() const {
  if (video.empty() || calibration.empty() || out.empty()) {
    return absl::InvalidArgumentError(
        "overlay: --video, --calibration and --out are required");
  }
  if (poses.empty() || poses.size() > 4)
    return absl::InvalidArgumentError("overlay: give 1 to 4 pose CSVs");
  if (every < 1)
    return absl::InvalidArgumentError("overlay: --every must be at least 1");
  if (first_frame < 0 || (last_frame >= 0 && last_frame < first_frame)) {
    return absl::InvalidArgumentError("overlay: bad frame range");
  }
  return absl::OkStatus();
}

absl::Status RenderOverlay(const OverlayOptions& o, int64_t* written) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  absl::StatusOr<core::Calibration> cal = core::ReadCalFile(o.calibration);
  if (!cal.ok()) return cal.status();
  std::vector<core::PoseSequence> sequences;
  for (const std::string& path : o.poses) {
    absl::StatusOr<core::PoseSequence> seq = core::ReadPoseCsv(path);
    if (!seq.ok()) return seq.status();
    sequences.push_back(std::move(*seq));
  }
  absl::StatusOr<core::VideoReader> reader = core::VideoReader::Open(o.video);
  if (!reader.ok()) return reader.status();
  cal->width = reader->size().width;
  cal->height = reader->size().height;
  absl::StatusOr<core::Camera> camera = core::Camera::Create(*cal);
  if (!camera.ok()) return camera.status();

  const bool to_video = absl::EndsWith(o.out, ".avi");
  std::unique_ptr<cv::VideoWriter> writer;
  if (to_video) {
    absl::StatusOr<std::unique_ptr<cv::VideoWriter>> w = core::OpenMjpegWriter(
        o.out, reader->fps() > 0 ? reader->fps() : 60, reader->size());
    if (!w.ok()) return w.status();
    writer = std::move(*w);
  } else {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec)
      return absl::UnavailableError(absl::StrCat(o.out, ": ", ec.message()));
  }
  const cv::Scalar colours[] = {
      {60, 220, 60}, {60, 60, 230}, {230, 120, 40}, {40, 220, 230}};
  cv::Mat frame;
  int64_t count = 0;
  for (int64_t f = 0; reader->Read(&frame); ++f) {
    if (f < o.first_frame || (f - o.first_frame) % o.every != 0) continue;
    if (o.last_frame >= 0 && f > o.last_frame) break;
    for (std::size_t s = 0; s < sequences.size(); ++s) {
      if (const core::Joints* joints = sequences[s].Find(f))
        DrawSkeleton(*camera, *joints, colours[s], &frame);
    }
    cv::putText(frame, absl::StrCat("frame ", f), {8, 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
    try {
      if (to_video) {
        writer->write(frame);
      } else {
        const std::string path = (std::filesystem::path(o.out) /
                                  absl::StrFormat("frame_%06d.png", f))
                                     .string();
        if (!cv::imwrite(path, frame))
          return absl::UnavailableError(absl::StrCat(path, ": cannot write"));
      }
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("overlay: ", e.what()));
    }
    ++count;
  }
  if (count == 0)
    return absl::InvalidArgumentError(
        "overlay: no frame of the video is in the requested range");
  if (written) *written = count;
  return absl::OkStatus();
}

}  // namespace posestream::client
