#include "core/geometry/body_model.h"

#include <Eigen/Geometry>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/geometry/pose.h"

namespace posestream::core {
namespace {

// Any unit vector perpendicular to `axis` (unit), stable across small changes.
Eigen::Vector3d AnyPerpendicular(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d helper = std::abs(axis.z()) < 0.9
                                     ? Eigen::Vector3d::UnitZ()
                                     : Eigen::Vector3d::UnitX();
  return axis.cross(helper).normalized();
}

Eigen::Vector3d SafeDirection(const Eigen::Vector3d& from,
                              const Eigen::Vector3d& to) {
  const Eigen::Vector3d d = to - from;
  const double n = d.norm();
  return n > 1e-9 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitZ();
}

}  // namespace

BodyShape BodyShape::ForHeight(double height_mm) {
  // Proportions of a 1750 mm adult in loose clothing, in mm.
  const double s = height_mm / 1750.0;
  BodyShape shape;
  auto round = [s](double r0, double r1, double ext0 = 0, double ext1 = 0) {
    return PartShape{r0 * s, r1 * s, r0 * s, r1 * s, ext0 * s, ext1 * s};
  };
  shape.parts[kTorso] =
      PartShape{150 * s, 165 * s, 95 * s, 105 * s, 70 * s, 20 * s};
  shape.parts[kHeadPart] = round(85, 95, -60, 95);
  shape.parts[kLUpperArm] = shape.parts[kRUpperArm] = round(48, 40, 20, 0);
  shape.parts[kLLowerArm] = shape.parts[kRLowerArm] = round(38, 30, 0, 70);
  shape.parts[kLUpperLeg] = shape.parts[kRUpperLeg] = round(80, 55);
  shape.parts[kLLowerLeg] = shape.parts[kRLowerLeg] = round(52, 40, 0, 40);
  return shape;
}

absl::Status BodyShape::Validate() const {
  for (int p = 0; p < kNumBodyParts; ++p) {
    const PartShape& s = parts[p];
    const double sizes[] = {s.proximal_width, s.distal_width, s.proximal_depth,
                            s.distal_depth};
    for (double v : sizes) {
      if (!std::isfinite(v) || v <= 0 || v > 1000) {
        return absl::InvalidArgumentError(
            absl::StrCat("body shape: part ", kBodyParts[p].name,
                         " has a size outside (0, 1000] mm"));
      }
    }
    if (!std::isfinite(s.proximal_extension) ||
        !std::isfinite(s.distal_extension) ||
        std::abs(s.proximal_extension) > 1000 ||
        std::abs(s.distal_extension) > 1000) {
      return absl::InvalidArgumentError(
          absl::StrCat("body shape: part ", kBodyParts[p].name,
                       " has an extension outside ±1000 mm"));
    }
  }
  return absl::OkStatus();
}

PlacedPart MakeRoundPart(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         double radius0, double radius1) {
  const Eigen::Vector3d axis = SafeDirection(a, b);
  PlacedPart part;
  part.start = a;
  part.end = b;
  part.width_axis = AnyPerpendicular(axis);
  part.depth_axis = axis.cross(part.width_axis);
  part.start_width = part.start_depth = radius0;
  part.end_width = part.end_depth = radius1;
  return part;
}

std::array<PlacedPart, kNumBodyParts> PlaceBodyParts(const Joints& j,
                                                     const BodyShape& shape) {
  std::array<PlacedPart, kNumBodyParts> placed;
  for (int p = 0; p < kNumBodyParts; ++p) {
    const PartShape& s = shape.parts[p];
    const Eigen::Vector3d a = j.col(kBodyParts[p].proximal);
    const Eigen::Vector3d b = j.col(kBodyParts[p].distal);
    const Eigen::Vector3d axis = SafeDirection(a, b);
    PlacedPart& part = placed[p];
    part.start = a - s.proximal_extension * axis;
    part.end = b + s.distal_extension * axis;
    part.width_axis = AnyPerpendicular(axis);
    part.start_width = s.proximal_width;
    part.end_width = s.distal_width;
    part.start_depth = s.proximal_depth;
    part.end_depth = s.distal_depth;
    if (p == kTorso) {
      const Eigen::Vector3d hips = j.col(kRHip) - j.col(kLHip);
      const Eigen::Vector3d x = hips - hips.dot(axis) * axis;
      if (x.norm() > 1e-6) part.width_axis = x.normalized();
    }
    part.depth_axis = axis.cross(part.width_axis);
  }
  return placed;
}

}  // namespace posestream::core
