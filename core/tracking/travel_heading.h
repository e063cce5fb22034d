#ifndef POSESTREAM_CORE_TRACKING_TRAVEL_HEADING_H_
#define POSESTREAM_CORE_TRACKING_TRAVEL_HEADING_H_

#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose.h"
#include "core/tracking/motion_model.h"

namespace posestream::core {

// A walker faces where they go: over half a second the direction of travel on
// the floor stays within a few degrees of the heading (5-7 degrees median,
// 10-19 at the 99th percentile on the generated and the CMU walks). The filter's
// heading is otherwise a random walk that the silhouette barely corrects,
// because a body seen from the front and from the back casts nearly the same
// shape.

// Learns Dynamics::travel_heading_offset and _agreement from training states
// in gap-free runs (indices into `states`): the floor displacement over
// +-15 frames against the heading, where the walker covers at least half of
// `dyn->speed` (mm/frame) per frame. Leaves both at 0 when nothing moved.
void LearnTravelHeading(const std::vector<std::vector<int>>& runs,
                        const std::vector<PoseState>& states, Dynamics* dyn);

struct TravelPull {
  double gain = 0;  // the fraction (0..1) of the way turned per prediction
  // Disagreements up to this (rad) are left to the image: travel and heading
  // differ by that much in a real walk (10-19 degrees at the 99th percentile
  // of the walks checked), and a depth error along the camera ray turns
  // the estimated travel further than that.
  double dead_zone_rad = 0;
  // Of the model's travel_heading_agreement: a walk agrees at 0.99.
  static constexpr double kMinAgreement = 0.9;
  double min_agreement = kMinAgreement;
};

// The turn (rad) that brings `heading` (o_z, rad) `pull.gain` of the way from
// the dead zone's edge to the heading that its floor velocity (mm/frame)
// implies, scaled down below the model's typical speed. 0 inside the dead
// zone, when the model's agreement is below `pull.min_agreement`, or when
// nothing moves.
double TurnTowardTravel(double heading, const Eigen::Vector2d& velocity,
                        const Dynamics& dyn, const TravelPull& pull);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_TRAVEL_HEADING_H_
