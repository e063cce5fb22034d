#ifndef POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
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
// The empty scene seen by camera `camera_name` (the `camera_index`-th of the
// dataset, whose noise stream it selects), `frames` long, at
// ROOT/Background/Background_1_(camera).avi; `progress` (optional) is told the
// path. Both suites write the same backgrounds for the same seed.
absl::Status WriteBackgroundVideo(const std::string& out_dir,
                                  const std::string& camera_name,
                                  std::size_t camera_index, uint64_t seed,
                                  int frames, double fps, int quality,
                                  const SceneRenderer& scene,
                                  const std::function<void(const std::string&)>&
                                      progress);

}  // namespace posestream::core::internal

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_
