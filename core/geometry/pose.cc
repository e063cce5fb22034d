#include "core/geometry/pose.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/status/status.h"

namespace posestream::core {

Eigen::Matrix3d RotationFromOrientation(const Eigen::Vector3d& o) {
  return (Eigen::AngleAxisd(o.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(o.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(o.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d OrientationFromRotation(const Eigen::Matrix3d& r) {
  const double oy = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double ox = std::atan2(r(2, 1), r(2, 2));
  const double oz = std::atan2(r(1, 0), r(0, 0));
  return {ox, oy, oz};
}

absl::StatusOr<Eigen::Matrix3d> BodyFrame(const Joints& j) {
  const Eigen::Vector3d spine = j.col(kThorax) - j.col(kPelvis);
  if (spine.norm() < 1e-6) {
    return absl::InvalidArgumentError(
        "degenerate pose: pelvis and thorax coincide");
  }
  const Eigen::Vector3d z = spine.normalized();
  const Eigen::Vector3d hips = j.col(kRHip) - j.col(kLHip);
  const Eigen::Vector3d x_raw = hips - hips.dot(z) * z;
  if (x_raw.norm() < 1e-6) {
    return absl::InvalidArgumentError(
        "degenerate pose: hips parallel to the spine");
  }
  const Eigen::Vector3d x = x_raw.normalized();
  Eigen::Matrix3d frame;
  frame.col(0) = x;
  frame.col(1) = z.cross(x);
  frame.col(2) = z;
  return frame;
}

absl::StatusOr<PoseState> StateFromJoints(const Joints& j) {
  if (!j.allFinite())
    return absl::InvalidArgumentError("pose has non-finite coordinates");
  absl::StatusOr<Eigen::Matrix3d> frame = BodyFrame(j);
  if (!frame.ok()) return frame.status();
  PoseState s;
  s.root = j.col(kPelvis);
  s.orientation = OrientationFromRotation(*frame);
  // Use R(o) rebuilt from the angles so that JointsFromState inverts exactly.
  const Eigen::Matrix3d r = RotationFromOrientation(s.orientation);
  for (int k = 1; k < kNumJoints; ++k) {
    s.local.col(k - 1) = r.transpose() * (j.col(k) - s.root);
  }
  return s;
}

Joints JointsFromState(const PoseState& s) {
  const Eigen::Matrix3d r = RotationFromOrientation(s.orientation);
  Joints j;
  j.col(kPelvis) = s.root;
  for (int k = 1; k < kNumJoints; ++k)
    j.col(k) = r * s.local.col(k - 1) + s.root;
  return j;
}

double PelvisOffsetFromFeet(const Joints& j) {
  const Eigen::Vector2d a = j.col(kLAnkle).head<2>();
  const Eigen::Vector2d ab = j.col(kRAnkle).head<2>() - a;
  const Eigen::Vector2d ap = j.col(kPelvis).head<2>() - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0 ? std::clamp(ap.dot(ab) / length2, 0.0, 1.0) : 0;
  return (ap - t * ab).norm();
}

double WrapAngle(double a) {
  constexpr double kTwoPi = 2 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a <= 0) a += kTwoPi;
  return a - std::numbers::pi;
}

}  // namespace posestream::core
