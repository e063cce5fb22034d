#include "core/tracking/representation_floor.h"

#include "core/geometry/pose.h"

namespace posestream::core {

absl::StatusOr<Joints> BestExpressiblePose(const MotionModel& model,
                                           const Joints& truth) {
  absl::StatusOr<PoseState> state = StateFromJoints(truth);
  if (!state.ok()) return state.status();
  Eigen::VectorXd g = model.Coefficients(state->local);
  model.Clamp(&g);
  state->local = model.Reconstruct(g);
  return JointsFromState(*state);
}

}  // namespace posestream::core
