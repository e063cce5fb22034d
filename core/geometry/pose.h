#ifndef POSESTREAM_CORE_GEOMETRY_POSE_H_
#define POSESTREAM_CORE_GEOMETRY_POSE_H_

#include <Eigen/Core>

#include "absl/status/statusor.h"
#include "core/geometry/skeleton.h"

namespace posestream::core {

// The 14 non-root joints in the body frame (mm), column j-1 for joint j: the 42
// coordinates p of the paper.
using LocalJoints = Eigen::Matrix<double, 3, kNumJoints - 1>;

// The paper's state x = (r, o, p) (DESIGN §4).
struct PoseState {
  Eigen::Vector3d root = Eigen::Vector3d::Zero();  // r: pelvis, world mm
  Eigen::Vector3d orientation =
      Eigen::Vector3d::Zero();              // o = (ox, oy, oz), rad
  LocalJoints local = LocalJoints::Zero();  // p: body frame, mm
};

// R(o) = Rz(oz) Ry(oy) Rx(ox): body frame -> world frame.
Eigen::Matrix3d RotationFromOrientation(const Eigen::Vector3d& orientation);
// The inverse of RotationFromOrientation, with oy in [-pi/2, pi/2] and ox, oz
// in
// (-pi, pi].
Eigen::Vector3d OrientationFromRotation(const Eigen::Matrix3d& rotation);

// The body frame of a pose in world mm, as a rotation body -> world (columns
// are the body axes): z along pelvis -> thorax, x from the left hip to the
// right hip made orthogonal to z, y = z × x (forward for an upright person).
// Fails on a degenerate pose (coincident pelvis and thorax, or hips parallel to
// the spine).
absl::StatusOr<Eigen::Matrix3d> BodyFrame(const Joints& world_joints);

// joints (world mm) -> (r, o, p).
absl::StatusOr<PoseState> StateFromJoints(const Joints& world_joints);
// (r, o, p) -> joints (world mm): J_j = R(o) p_j + r.
Joints JointsFromState(const PoseState& state);

// Wraps an angle (rad) into (-pi, pi].
double WrapAngle(double radians);

// How far (mm, on the floor: x and y of world mm) the pelvis stands off the
// segment between the two ankles. A walker's stays within about 10 cm of it
// (the pelvis is over the stance foot or between the feet).
double PelvisOffsetFromFeet(const Joints& world_joints);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_GEOMETRY_POSE_H_
