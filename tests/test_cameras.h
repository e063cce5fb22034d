#ifndef POSESTREAM_TESTS_TEST_CAMERAS_H_
#define POSESTREAM_TESTS_TEST_CAMERAS_H_

#include <Eigen/Core>

#include "core/geometry/camera.h"

namespace posestream::core {

// A distortion-free 640x480 camera `distance` mm in front of `target` (on world
// -y from it), looking along +y, image up = world up. The principal point may
// be set off the pixel grid so that edges do not fall on pixel centres.
inline Camera FrontCamera(const Eigen::Vector3d& target, double distance,
                          double focal = 760, double cx = 320,
                          double cy = 240) {
  Calibration cal;
  cal.fx = cal.fy = focal;
  cal.cx = cx;
  cal.cy = cy;
  cal.rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  cal.translation = -cal.rotation * (target + Eigen::Vector3d(0, -distance, 0));
  return *Camera::Create(cal);
}

}  // namespace posestream::core

#endif  // POSESTREAM_TESTS_TEST_CAMERAS_H_
