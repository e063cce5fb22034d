#ifndef POSESTREAM_CORE_TRACKING_TRAVEL_HEADING_H_
#define POSESTREAM_CORE_TRACKING_TRAVEL_HEADING_H_

#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose.h"
#include "core/tracking/motion_model.h"

namespace posestream::core {

// A walker faces where they go: over half a second the direction of travel on
// the floor stays within a few degrees of the heading (5-7 degrees median,
// 16 at the 99th percentile on the generated and the CMU walks). The filter's
// heading is otherwise a random walk that the silhouette barely corrects,
// because a body seen from the front and from the back casts nearly the same
// shape.

// Learns Dynamics::travel_heading_offset and _agreement from training states
// in gap-free runs (indices into `states`): the floor displacement over
// +-15 frames against the heading, where the walker covers at least half of
// `dyn->speed` (mm/frame) per frame. Leaves both at 0 when nothing moved.
void LearnTravelHeading(const std::vector<std::vector<int>>& runs,
                        const std::vector<PoseState>& states, Dynamics* dyn);

// The turn (rad) that brings `heading` (o_z, rad) `gain` (0..1) of the way to
// the heading its floor velocity (mm/frame) implies, scaled down below the
// model's typical speed. 0 when the model's agreement is below
// `min_agreement` or nothing moves.
double TurnTowardTravel(double heading, const Eigen::Vector2d& velocity,
                        const Dynamics& dyn, double gain,
                        double min_agreement);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_TRAVEL_HEADING_H_
