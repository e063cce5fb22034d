#include "proto/proto_conversion.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace posestream::wire {

absl::StatusOr<core::Calibration> FromProto(const v1::Calibration& p) {
  if (p.distortion_size() != 5)
    return absl::InvalidArgumentError(
        "camera.distortion must have 5 values (k1 k2 p1 p2 k3)");
  if (p.rotation_size() != 9)
    return absl::InvalidArgumentError(
        "camera.rotation must have 9 values (row-major)");
  if (p.translation_size() != 3)
    return absl::InvalidArgumentError(
        "camera.translation must have 3 values (mm)");
  core::Calibration c;
  c.fx = p.fx();
  c.fy = p.fy();
  c.cx = p.cx();
  c.cy = p.cy();
  c.skew = p.skew();
  for (int i = 0; i < 5; ++i) c.distortion[i] = p.distortion(i);
  for (int i = 0; i < 9; ++i) c.rotation(i / 3, i % 3) = p.rotation(i);
  for (int i = 0; i < 3; ++i) c.translation[i] = p.translation(i);
  c.width = p.width();
  c.height = p.height();
  if (absl::Status s = c.Validate(); !s.ok())
    return absl::InvalidArgumentError(absl::StrCat("camera: ", s.message()));
  return c;
}

v1::Calibration ToProto(const core::Calibration& c) {
  v1::Calibration p;
  p.set_fx(c.fx);
  p.set_fy(c.fy);
  p.set_cx(c.cx);
  p.set_cy(c.cy);
  p.set_skew(c.skew);
  for (double d : c.distortion) p.add_distortion(d);
  for (int i = 0; i < 9; ++i) p.add_rotation(c.rotation(i / 3, i % 3));
  for (int i = 0; i < 3; ++i) p.add_translation(c.translation[i]);
  p.set_width(c.width);
  p.set_height(c.height);
  return p;
}

absl::StatusOr<core::Joints> JointsFromProto(const v1::Pose& pose) {
  if (pose.joints_size() != core::kNumJoints) {
    return absl::InvalidArgumentError(
        absl::StrCat("pose must have 15 joints, has ", pose.joints_size()));
  }
  core::Joints j;
  for (int k = 0; k < core::kNumJoints; ++k)
    j.col(k) = Eigen::Vector3d(pose.joints(k).x(), pose.joints(k).y(),
                               pose.joints(k).z());
  if (!j.allFinite())
    return absl::InvalidArgumentError("pose has non-finite coordinates");
  return j;
}

absl::StatusOr<core::ParticleFilter::Options> FilterOptionsFromProto(
    const v1::TrackerConfig& c, int max_particles) {
  core::ParticleFilter::Options o;
  switch (c.algorithm()) {
    case v1::ALGORITHM_UNSPECIFIED:
    case v1::ICPF:
      o.algorithm = core::Algorithm::kIcpf;
      break;
    case v1::CONDENSATION:
      o.algorithm = core::Algorithm::kCondensation;
      break;
    case v1::APSOPF:
      o.algorithm = core::Algorithm::kApsopf;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("unknown algorithm ", c.algorithm()));
  }
  if (c.num_particles() < 0 || c.num_particles() > max_particles) {
    return absl::InvalidArgumentError(
        absl::StrCat("num_particles must be in 1..", max_particles));
  }
  if (c.num_particles() > 0) o.num_particles = c.num_particles();
  if (c.seed() != 0) o.seed = c.seed();
  if (c.fixed_particle_count()) o.adaptive.enabled = false;
  if (c.min_particles() < 0 || c.min_particles() > max_particles) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_particles must be in 0..", max_particles));
  }
  if (c.min_particles() > 0) o.adaptive.min_particles = c.min_particles();
  // proto3 booleans default to false: a config that sets neither constraint
  // means both.
  if (c.limb_constraint() || c.joint_constraint()) {
    o.limb_constraint = c.limb_constraint();
    o.joint_constraint = c.joint_constraint();
  }
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  return o;
}

v1::Algorithm AlgorithmToProto(core::Algorithm a) {
  switch (a) {
    case core::Algorithm::kIcpf:
      return v1::ICPF;
    case core::Algorithm::kCondensation:
      return v1::CONDENSATION;
    case core::Algorithm::kApsopf:
      return v1::APSOPF;
  }
  return v1::ALGORITHM_UNSPECIFIED;
}

void FillEstimate(const core::FrameResult& r, v1::PoseEstimate* out) {
  out->Clear();
  out->set_frame_index(r.frame_index);
  v1::Pose* pose = out->mutable_pose();
  for (int j = 0; j < core::kNumJoints; ++j) {
    v1::Point3* p = pose->add_joints();
    p->set_x(r.estimate.joints(0, j));
    p->set_y(r.estimate.joints(1, j));
    p->set_z(r.estimate.joints(2, j));
    v1::Point2* q = out->add_joints_2d();
    q->set_u(r.joints_2d(0, j));
    q->set_v(r.joints_2d(1, j));
  }
  pose->mutable_root()->set_x(r.estimate.state.root.x());
  pose->mutable_root()->set_y(r.estimate.state.root.y());
  pose->mutable_root()->set_z(r.estimate.state.root.z());
  pose->mutable_orientation()->set_x(r.estimate.state.orientation.x());
  pose->mutable_orientation()->set_y(r.estimate.state.orientation.y());
  pose->mutable_orientation()->set_z(r.estimate.state.orientation.z());
  for (int k = 0; k < r.estimate.g.size(); ++k)
    pose->add_coefficients(r.estimate.g[k]);
  v1::FrameStats* s = out->mutable_stats();
  s->set_particles_evaluated(r.estimate.particles_evaluated);
  s->set_particles_pruned(r.estimate.particles_pruned);
  s->set_extra_rounds(r.estimate.extra_rounds);
  s->set_effective_sample_size(r.estimate.effective_sample_size);
  s->set_decode_us(r.decode_us);
  s->set_evidence_us(r.evidence_us);
  s->set_filter_us(r.filter_us);
  s->set_total_us(r.total_us);
  s->set_particles_reseeded(r.estimate.particles_reseeded);
  s->set_particles_used(r.estimate.particles_used);
  out->set_confidence(r.quality.confidence);
  out->set_track_state(TrackStateToProto(r.quality.state));
  out->set_lag_frames(r.lag_frames);
}

v1::TrackState TrackStateToProto(core::TrackState state) {
  switch (state) {
    case core::TrackState::kTracking:
      return v1::TRACKING;
    case core::TrackState::kLost:
      return v1::LOST;
    case core::TrackState::kReacquiring:
      return v1::REACQUIRING;
  }
  return v1::TRACK_STATE_UNSPECIFIED;
}

}  // namespace posestream::wire
