#include "core/synth/synth.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/videoio.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/formats/humaneva.h"
#include "core/formats/pose_csv.h"
#include "core/formats/video_writer.h"
#include "core/support/text_file.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_random.h"
#include "core/synth/synth_scene.h"
#include "core/synth/synth_writing.h"

namespace posestream::core {
namespace fs = std::filesystem;
using internal::MakeDirs;
using internal::ToSequence;
using internal::WriteVideo;

namespace {

constexpr double kPi = std::numbers::pi;

// Where each camera stands (azimuth of its position about the walking area,
// rad), how far (mm), how high (mm), and its focal length (px) and radial
// distortion.
struct CameraPlacement {
  double azimuth, distance, height, focal, k1, k2;
};
constexpr CameraPlacement kPlacements[] = {
    {-0.50 * kPi, 4800, 1750, 765, -0.28, 0.10},
    {0.18 * kPi, 4650, 1900, 740, -0.22, 0.07},
    {0.80 * kPi, 5000, 1650, 712, -0.25, 0.08},
};

}  // namespace

absl::Status SynthOptions::Validate() const {
  if (out_dir.empty())
    return absl::InvalidArgumentError("synth: --out is required");
  if (frames < 1 || frames > 100000)
    return absl::InvalidArgumentError("synth: frames must be in 1..100000");
  if (train_frames < 1 || train_frames > 100000) {
    return absl::InvalidArgumentError(
        "synth: train_frames must be in 1..100000");
  }
  if (background_frames < 1 || background_frames > 1000) {
    return absl::InvalidArgumentError(
        "synth: background_frames must be in 1..1000");
  }
  if (cameras.empty()) return absl::InvalidArgumentError("synth: no camera");
  if (!(fps > 0 && fps <= 240))
    return absl::InvalidArgumentError("synth: fps must be in (0, 240]");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    return absl::InvalidArgumentError("synth: jpeg_quality must be in 1..100");
  for (const std::string& c : cameras) {
    if (absl::StatusOr<Calibration> cal = SynthCalibration(c, seed); !cal.ok())
      return cal.status();
  }
  return absl::OkStatus();
}

absl::StatusOr<Calibration> SynthCalibration(const std::string& camera,
                                             uint64_t seed) {
  int index = -1;
  for (int i = 0; i < 3; ++i) {
    if (camera == absl::StrCat("C", i + 1)) index = i;
  }
  if (index < 0)
    return absl::InvalidArgumentError(
        absl::StrCat("synth: unknown camera '", camera, "' (C1, C2, C3)"));
  const CameraPlacement& p = kPlacements[index];
  SynthRng rng(Rng::Derive(seed, 200 + index));
  const double azimuth = p.azimuth + 0.03 * rng.Normal();
  const double distance = p.distance + 60 * rng.Normal();
  const Eigen::Vector3d centre(distance * std::cos(azimuth),
                               distance * std::sin(azimuth),
                               p.height + 40 * rng.Normal());
  const Eigen::Vector3d target(80 * rng.Normal(), 80 * rng.Normal(), 850);
  // Camera axes in world: z forward (to the target), x right, y down.
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Calibration cal;
  cal.rotation.row(0) = x;
  cal.rotation.row(1) = y;
  cal.rotation.row(2) = z;
  // A small roll, as a tripod never stands exactly level.
  const double roll = 0.01 * rng.Normal();
  const Eigen::Matrix3d roll_r =
      (Eigen::Matrix3d() << std::cos(roll), -std::sin(roll), 0, std::sin(roll),
       std::cos(roll), 0, 0, 0, 1)
          .finished();
  cal.rotation = roll_r * cal.rotation;
  cal.translation = -cal.rotation * centre;
  cal.fx = p.focal * (1 + 0.005 * rng.Normal());
  cal.fy = cal.fx * (1 + 0.001 * rng.Normal());
  cal.cx = 320 + 8 * rng.Normal();
  cal.cy = 240 + 8 * rng.Normal();
  cal.skew = 0;
  cal.distortion = {p.k1, p.k2, 0.0008 * rng.Normal(), 0.0008 * rng.Normal(),
                    0};
  cal.width = 640;
  cal.height = 480;
  if (absl::Status s = cal.Validate(); !s.ok()) return s;
  return cal;
}

absl::Status GenerateDataset(
    const SynthOptions& o,
    const std::function<void(const std::string&)>& progress) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  const std::string subject = "S1";
  const fs::path root(o.out_dir);
  for (const char* dir : {"Background", "S1/Image_Data", "S1/Calibration_Data",
                          "S1/Sync_Data", "S1/Mocap_Data"}) {
    if (absl::Status s = MakeDirs((root / dir).string()); !s.ok()) return s;
  }
  // One subject: the body and clothes are the same in every trial.
  SynthRng subject_rng(Rng::Derive(o.seed, 1));
  const SynthBody body =
      SynthBody::ForHeight(1710 + 80 * subject_rng.Uniform());
  const SynthAppearance look = SynthAppearance::FromSeed(o.seed);

  struct Trial {
    int number;
    int frames;
    WalkOptions walk;
  };
  std::vector<Trial> trials;
  {
    SynthRng rng(Rng::Derive(o.seed, 2));
    WalkOptions test;
    test.seed = Rng::Derive(o.seed, 11);
    test.frames = o.frames;
    test.fps = o.fps;
    test.speed = rng.Uniform(1250, 1450);
    test.stride_length = rng.Uniform(1380, 1500);
    test.start_angle = rng.Uniform(0, 2 * kPi);
    trials.push_back({1, o.frames, test});
    WalkOptions train = test;
    train.seed = Rng::Derive(o.seed, 33);
    train.frames = o.train_frames;
    train.speed = rng.Uniform(1200, 1500);
    train.stride_length = rng.Uniform(1350, 1520);
    train.start_angle = rng.Uniform(0, 2 * kPi);
    trials.push_back({3, o.train_frames, train});
  }
  std::vector<std::vector<WalkFrame>> walks;
  for (const Trial& t : trials) {
    absl::StatusOr<std::vector<WalkFrame>> walk = GenerateWalk(t.walk, body);
    if (!walk.ok()) return walk.status();
    walks.push_back(std::move(*walk));
  }
  // Walking_3 is HumanEva's motion-only training trial.
  if (absl::Status s = WritePoseCsv(
          MotionPath(o.out_dir, subject, "Walking", 3), ToSequence(walks[1]));
      !s.ok()) {
    return s;
  }

  for (std::size_t ci = 0; ci < o.cameras.size(); ++ci) {
    const std::string& cam_name = o.cameras[ci];
    absl::StatusOr<SceneRenderer> camera_scene = internal::SetUpCamera(
        o.out_dir, cam_name, ci, {subject}, o.seed, o.background_frames, o.fps,
        o.jpeg_quality, progress);
    if (!camera_scene.ok()) return camera_scene.status();
    const SceneRenderer& scene = *camera_scene;
    const cv::Size size(scene.camera().width(), scene.camera().height());
    for (std::size_t ti = 0; ti < trials.size(); ++ti) {
      const Trial& t = trials[ti];
      if (t.number == 3 && !o.training_videos) continue;
      const TrialId id{subject, "Walking", t.number, cam_name};
      SynthRng rng(Rng::Derive(o.seed, 1000 * t.number + ci));
      const auto& walk = walks[ti];
      if (absl::Status s = WriteVideo(
              VideoPath(o.out_dir, id), static_cast<int>(walk.size()), size,
              o.fps, o.jpeg_quality,
              [&](int f) {
                return scene.RenderPerson(walk[f], body, look, rng);
              });
          !s.ok()) {
        return s;
      }
      if (absl::Status s = WritePoseCsv(GroundTruthPath(o.out_dir, id),
                                        ToSequence(walks[ti]));
          !s.ok())
        return s;
      // The cameras and the motion are synchronous: image frame f is mocap
      // frame f.
      if (absl::Status s = WriteTextFile(SyncPath(o.out_dir, id), "0 0 1\n");
          !s.ok())
        return s;
      if (progress) progress(VideoPath(o.out_dir, id));
    }
  }
  const std::string info = absl::StrFormat(
      "{\"generator\": \"posestream synth\", \"seed\": %d, \"frames\": %d, "
      "\"train_frames\": %d, "
      "\"fps\": %g, \"subject_height_mm\": %.1f}\n",
      o.seed, o.frames, o.train_frames, o.fps, body.height);
  return WriteTextFile((root / "synth.json").string(), info);
}

}  // namespace posestream::core
