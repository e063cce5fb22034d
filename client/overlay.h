#ifndef POSESTREAM_CLIENT_OVERLAY_H_
#define POSESTREAM_CLIENT_OVERLAY_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/geometry/camera.h"
#include "core/geometry/skeleton.h"

namespace posestream::client {

// Draws the HumanEva-15 skeleton of a pose (world mm) projected through
// `camera` onto a BGR image of the camera's size: bones as lines, joints as
// dots.
void DrawSkeleton(const core::Camera& camera, const core::Joints& world_joints,
                  const cv::Scalar& colour, cv::Mat* image);

// `posestream overlay`: poses drawn over a video.
struct OverlayOptions {
  std::string video;
  std::string calibration;
  // Pose CSVs (world mm) drawn in turn in green, red, blue, yellow: truth
  // first.
  std::vector<std::string> poses;
  // A path ending in .avi writes an MJPG video; anything else is a directory of
  // frame_NNNNNN.png files.
  std::string out;
  int64_t first_frame = 0;
  int64_t last_frame = -1;  // inclusive; -1 for the end of the video
  int every = 1;            // draw every n-th frame
  absl::Status Validate() const;
};

// Returns the number of frames written through `written` (optional).
absl::Status RenderOverlay(const OverlayOptions& options,
                           int64_t* written = nullptr);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_OVERLAY_H_
