#ifndef POSESTREAM_CORE_GEOMETRY_BODY_MODEL_H_
#define POSESTREAM_CORE_GEOMETRY_BODY_MODEL_H_

#include <Eigen/Core>
#include <array>
#include <string_view>

#include "absl/status/status.h"
#include "core/geometry/skeleton.h"

namespace posestream::core {

// The paper's 10-part body model (§IV-B): the torso an elliptical cylinder, the
// head a cylinder, the upper and lower arms and legs truncated cones.
inline constexpr int kNumBodyParts = 10;

enum BodyPart : int {
  kTorso = 0,
  kHeadPart = 1,
  kLUpperArm = 2,
  kLLowerArm = 3,
  kRUpperArm = 4,
  kRLowerArm = 5,
  kLUpperLeg = 6,
  kLLowerLeg = 7,
  kRUpperLeg = 8,
  kRLowerLeg = 9,
};

struct BodyPartJoints {
  const char* name;
  int proximal;  // joint the part starts at
  int distal;    // joint the part ends at
};

inline constexpr std::array<BodyPartJoints, kNumBodyParts> kBodyParts = {{
    {"torso", kPelvis, kThorax},
    {"head", kThorax, kHead},
    {"lupperarm", kLShoulder, kLElbow},
    {"llowerarm", kLElbow, kLWrist},
    {"rupperarm", kRShoulder, kRElbow},
    {"rlowerarm", kRElbow, kRWrist},
    {"lupperleg", kLHip, kLKnee},
    {"llowerleg", kLKnee, kLAnkle},
    {"rupperleg", kRHip, kRKnee},
    {"rlowerleg", kRKnee, kRAnkle},
}};

// Cross-section of one part at its two ends (mm). For the torso `width` is the
// semi-axis along the body's left-right axis and `depth` the front-back one;
// every other part is round (depth == width).
struct PartShape {
  double proximal_width = 0, distal_width = 0;  // mm
  double proximal_depth = 0, distal_depth = 0;  // mm
  // How far the solid reaches beyond its joints along its axis (mm): e.g. the
  // head reaches above the head joint and the torso below the pelvis.
  double proximal_extension = 0, distal_extension = 0;
};

struct BodyShape {
  std::array<PartShape, kNumBodyParts> parts;

  // Default proportions of an adult, scaled linearly by body height (mm).
  static BodyShape ForHeight(double height_mm);
  // Positive finite sizes; extensions not negative.
  absl::Status Validate() const;
};

// One part placed in the world: a solid whose cross-sections are ellipses,
// linearly interpolated from `start` to `end` (world mm).
struct PlacedPart {
  Eigen::Vector3d start, end;  // axis end points, world mm (extensions applied)
  Eigen::Vector3d width_axis;  // unit, perpendicular to the axis, world
  Eigen::Vector3d depth_axis;  // unit, perpendicular to both, world
  double start_width, end_width;  // semi-axes along width_axis, mm
  double start_depth, end_depth;  // semi-axes along depth_axis, mm
};

// Places the 10 parts for a pose (world mm). The torso's width axis is the body
// frame's x (hip to hip); a degenerate pose falls back to any perpendicular
// axis.
std::array<PlacedPart, kNumBodyParts> PlaceBodyParts(const Joints& world_joints,
                                                     const BodyShape& shape);

// A solid between two points whose cross-sections are circles (radius0 at a,
// radius1 at b, mm); the width axis is chosen perpendicular to b - a.
PlacedPart MakeRoundPart(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         double radius0, double radius1);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_GEOMETRY_BODY_MODEL_H_
