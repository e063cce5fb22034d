#ifndef POSESTREAM_CORE_SYNTH_SYNTH_HARD_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_HARD_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_occluder.h"

namespace posestream::core {

// `posestream synth --suite hard`: a dataset in the same HumanEva-I layout as
// the standard one, whose test trials each hold one thing a tracker must
// survive (docs/DATASET.md, "The hard suite"). Frame numbers are video frames
// (0-based, 60 Hz by default); lengths are in frames of the video.

// (a) Stretches of the motion left out of the video: the video's frames are
// consecutive, the person jumps between two of them.
struct CutCase {
  std::vector<int> at = {120, 260};      // first video frame after each cut
  std::vector<int> lengths = {110, 50};  // motion frames left out at each
  absl::Status Validate(int frames) const;
};

// (b) Clothes that take the colour of what is behind them: the trousers from
// `start` for `frames` frames, the shirt as well from `start + shirt_from`.
// The colour is, per camera, the mean of the empty scene behind that piece of
// clothing at `start`, divided by its mean shading, so that the rendered
// cloth matches the background on average while shading and texture remain.
struct CamouflageCase {
  int start = 160;
  int frames = 36;
  int shirt_from = 18;
  absl::Status Validate(int video_frames) const;
};

// (c) A panel (Panel: 0.8 x 2.1 m by default) slides across in front of the
// person, per camera: from `start` for `frames` frames it moves along a line
// `distance` mm in front of where the person is at the middle of the stretch
// (towards that camera), perpendicular to the line of sight, from outside
// the picture on one side to outside on the other. It hides part of the body,
// then all of it.
struct OccluderCase {
  int start = 150;
  int frames = 110;
  double distance = 1500;  // mm from the person towards the camera
  Panel panel;
  absl::Status Validate(int video_frames) const;
};

// (d) The person walks out of the picture and back, per camera: from
// `start_fraction` of the way to the outside point they head for a point
// `beyond` mm past the edge of that camera's picture (at the walking area's
// depth), turn there and walk back to the middle.
struct ExitCase {
  double beyond = 1000;      // mm past the picture's edge
  double turn_radius = 650;  // mm, the turn outside
  // Where the walk starts: this multiple of the outside point (world mm from
  // the middle of the walking area); negative is the far side.
  double start_fraction = -0.1;
  absl::Status Validate() const;
};

struct HardSuiteOptions {
  std::string out_dir;
  uint64_t seed = 1;
  int frames = 400;            // every test video, frames per camera
  int train_frames = 1500;     // Walking_3 motion (and videos) per subject
  int background_frames = 60;  // empty-scene frames per camera
  std::vector<std::string> cameras = {"C1", "C2", "C3"};
  double fps = 60;
  int jpeg_quality = 90;
  bool training_videos = true;
  // (e) The varied walk every S1 trial and both training trials use:
  // WalkOptions::step_variation and heading_wander (see synth_motion.h).
  double step_variation = 0.35;
  double heading_wander = 0.5;  // rad/s
  CutCase cuts;
  CamouflageCase camouflage;
  OccluderCase occluder;
  ExitCase exit;
  // (f) Subject S2's test motion: a CMU walk (ASF skeleton + AMC at 120 Hz).
  // Empty: no S2. The defaults are the repository's copy of CMU subject 35.
  std::string cmu_asf, cmu_amc;
  absl::Status Validate() const;

  // The defaults with every case's frame positions and lengths scaled from
  // 400 video frames to `frames` (at least 1 frame each), so that a shorter
  // or longer suite keeps every case.
  static HardSuiteOptions ForFrames(int frames);
};

// The varied walk (e) of the suite's trials: waypoints drawn inside the area
// every camera sees, a wandering heading, per-step changes of the gait; the
// speed, stride and start are drawn from `seed`.
WalkOptions HardSuiteWalk(const HardSuiteOptions& options, uint64_t seed,
                          int frames);

// Where the repository's copy of CMU subject 35 is (tests/data/cmu_mocap_35),
// as this build knows it: the default of --cmu_asf / --cmu_amc.
std::string DefaultCmuAsf();
std::string DefaultCmuAmc();

// Writes the hard suite (layout in docs/DATASET.md); `progress` (optional) is
// told each finished video's path.
absl::Status GenerateHardDataset(
    const HardSuiteOptions& options,
    const std::function<void(const std::string&)>& progress = {});

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_HARD_H_
