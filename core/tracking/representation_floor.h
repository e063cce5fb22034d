#ifndef POSESTREAM_CORE_TRACKING_REPRESENTATION_FLOOR_H_
#define POSESTREAM_CORE_TRACKING_REPRESENTATION_FLOOR_H_

#include "absl/status/statusor.h"
#include "core/geometry/skeleton.h"
#include "core/tracking/motion_model.h"

namespace posestream::core {

// The best pose a model can express for a true pose (world mm): the truth's
// body-frame joints projected onto the model's PCA space (coefficients clamped
// to their bounds, as the filter clamps them), placed with the true root and
// orientation. Its error against the truth is the representation floor: no
// tracker with this model can do better, so the tracker's own share of an
// error is the difference.
absl::StatusOr<Joints> BestExpressiblePose(const MotionModel& model,
                                           const Joints& truth);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_REPRESENTATION_FLOOR_H_
