#ifndef POSESTREAM_CORE_SYNTH_SYNTH_OCCLUDER_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_OCCLUDER_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace posestream::core {

// A movable partition standing on the floor: a thin upright box that the hard
// suite slides between a camera and the person. It is not in the background
// videos, so it is foreground to the tracker as the person is.
struct Panel {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // on the floor, world mm
  double yaw = 0;         // direction of its face normal, world rad about z
  double width = 800;     // mm, along the face
  double thickness = 40;  // mm, along the normal
  double height = 2100;   // mm, from the floor
  cv::Vec3f colour = cv::Vec3f(70, 110, 150);  // BGR 0..255, a wooden board
};

// Ray o + t d (world mm, d unit) against the panel: entry distance t (mm) and
// the face normal there; false when it misses.
bool IntersectPanel(const Panel& panel, const Eigen::Vector3d& o,
                    const Eigen::Vector3d& d, double* t, Eigen::Vector3d* n);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_OCCLUDER_H_
