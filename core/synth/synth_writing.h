#ifndef POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/formats/pose_csv.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_scene.h"

namespace posestream::core::internal {

// What both suites of the generator write with: streamed MJPG videos, folders,
// and walks as pose sequences numbered from 0.
absl::Status WriteVideo(const std::string& path, int count, cv::Size size,
                        double fps, int quality,
                        const std::function<cv::Mat(int)>& make);
absl::Status MakeDirs(const std::string& dir);
PoseSequence ToSequence(const std::vector<WalkFrame>& walk);
// Sets up one camera of a dataset, as both suites do: its calibration from the
// seed, written for every subject, and the empty scene it sees, written as a
// background video `background_frames` long at
// ROOT/Background/Background_1_(camera).avi (the `camera_index`-th camera's
// noise stream, so both suites write the same backgrounds for the same seed).
// `progress` (optional) is told the video's path. Returns the scene renderer,
// which holds the camera.
absl::StatusOr<SceneRenderer> SetUpCamera(
    const std::string& out_dir, const std::string& camera_name,
    std::size_t camera_index, const std::vector<std::string>& subjects,
    uint64_t seed, int background_frames, double fps, int quality,
    const std::function<void(const std::string&)>& progress);

}  // namespace posestream::core::internal

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_
