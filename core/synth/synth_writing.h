#ifndef POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/formats/pose_csv.h"
#include "core/synth/synth_motion.h"

namespace posestream::core::internal {

// What both suites of the generator write with: streamed MJPG videos, folders,
// and walks as pose sequences numbered from 0.
absl::Status WriteVideo(const std::string& path, int count, cv::Size size,
                        double fps, int quality,
                        const std::function<cv::Mat(int)>& make);
absl::Status MakeDirs(const std::string& dir);
PoseSequence ToSequence(const std::vector<WalkFrame>& walk);

}  // namespace posestream::core::internal

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_WRITING_H_
