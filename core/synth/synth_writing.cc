#include "core/synth/synth_writing.h"

#include <filesystem>
#include <opencv2/videoio.hpp>

#include "absl/strings/str_cat.h"
#include "core/formats/humaneva.h"
#include "core/formats/video_writer.h"
#include "core/synth/synth.h"

namespace posestream::core::internal {
namespace fs = std::filesystem;

// Streams `count` frames made by `make(f)` into an MJPG AVI, one at a time.
absl::Status WriteVideo(const std::string& path, int count, cv::Size size,
                        double fps, int quality,
                        const std::function<cv::Mat(int)>& make) {
  absl::StatusOr<std::unique_ptr<cv::VideoWriter>> writer =
      OpenMjpegWriter(path, fps, size, quality);
  if (!writer.ok()) return writer.status();
  try {
    for (int f = 0; f < count; ++f) (*writer)->write(make(f));
    (*writer)->release();
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat(path, ": ", e.what()));
  }
  return absl::OkStatus();
}

absl::StatusOr<SceneRenderer> SetUpCamera(
    const std::string& out_dir, const std::string& camera_name,
    std::size_t camera_index, const std::vector<std::string>& subjects,
    uint64_t seed, int background_frames, double fps, int quality,
    const std::function<void(const std::string&)>& progress) {
  absl::StatusOr<Calibration> cal = SynthCalibration(camera_name, seed);
  if (!cal.ok()) return cal.status();
  for (const std::string& subject : subjects) {
    if (absl::Status s = WriteCalFile(
            CalibrationPath(out_dir, subject, camera_name), *cal);
        !s.ok())
      return s;
  }
  absl::StatusOr<Camera> camera = Camera::Create(*cal);
  if (!camera.ok()) return camera.status();
  SceneRenderer scene(*camera, Rng::Derive(seed, 300));
  SynthRng rng(Rng::Derive(seed, 400 + camera_index));
  const std::string path = BackgroundVideoPath(out_dir, camera_name);
  const cv::Size size(scene.background().cols, scene.background().rows);
  if (absl::Status s =
          WriteVideo(path, background_frames, size, fps, quality,
                     [&](int) { return scene.RenderEmpty(rng); });
      !s.ok())
    return s;
  if (progress) progress(path);
  return scene;
}

PoseSequence ToSequence(const std::vector<WalkFrame>& walk) {
  PoseSequence seq;
  for (std::size_t f = 0; f < walk.size(); ++f)
    seq.Append(static_cast<int64_t>(f), walk[f].joints);
  return seq;
}

absl::Status MakeDirs(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return absl::UnavailableError(absl::StrCat(dir, ": ", ec.message()));
  return absl::OkStatus();
}

}  // namespace posestream::core::internal
