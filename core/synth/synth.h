#ifndef POSESTREAM_CORE_SYNTH_SYNTH_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/geometry/camera.h"

namespace posestream::core {

// What `posestream synth` writes: a dataset in the HumanEva-I layout (DESIGN
// §3) for subject S1 that stands in for HumanEva-I.
struct SynthOptions {
  std::string out_dir;
  uint64_t seed = 1;
  int frames = 600;            // Walking_1 video length per camera
  int train_frames = 1500;     // Walking_3 motion (and training video) length
  int background_frames = 60;  // empty-scene frames per camera
  std::vector<std::string> cameras = {"C1", "C2", "C3"};
  double fps = 60;
  int jpeg_quality = 90;  // MJPG quality, 1..100, used only without FFmpeg (see
                          // video_writer.h)
  bool training_videos =
      true;  // also write Walking_3_(Cn).avi and its ground truth
  absl::Status Validate() const;
};

// The calibration the generator uses for a camera name C1, C2 or C3 (640x480,
// focal 700-770 px, 4.6-5 m from the walking area, with lens distortion). The
// seed jitters every camera a little.
absl::StatusOr<Calibration> SynthCalibration(const std::string& camera,
                                             uint64_t seed);

// Writes the dataset; `progress` (optional) is told each finished video's path.
absl::Status GenerateDataset(
    const SynthOptions& options,
    const std::function<void(const std::string&)>& progress = {});

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_H_
