#ifndef POSESTREAM_PROTO_PROTO_CONVERSION_H_
#define POSESTREAM_PROTO_PROTO_CONVERSION_H_

#include "absl/status/statusor.h"
#include "core/geometry/camera.h"
#include "core/tracking/particle_filter.h"
#include "core/tracking/tracking_session.h"
#include "posestream/v1/tracker.pb.h"

namespace posestream::wire {

// Wire messages <-> core types. Every conversion from the wire checks what it
// reads.
absl::StatusOr<core::Calibration> FromProto(const v1::Calibration& c);
v1::Calibration ToProto(const core::Calibration& c);
// The 15 joints of a Pose (world mm).
absl::StatusOr<core::Joints> JointsFromProto(const v1::Pose& pose);
// Applies a TrackerConfig onto defaults; zero fields keep the defaults.
absl::StatusOr<core::ParticleFilter::Options> FilterOptionsFromProto(
    const v1::TrackerConfig& config, int max_particles);
v1::Algorithm AlgorithmToProto(core::Algorithm a);
void FillEstimate(const core::FrameResult& result, v1::PoseEstimate* out);
v1::TrackState TrackStateToProto(core::TrackState state);

}  // namespace posestream::wire

#endif  // POSESTREAM_PROTO_PROTO_CONVERSION_H_
