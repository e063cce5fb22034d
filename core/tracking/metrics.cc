#include "core/tracking/metrics.h"

#include <cmath>
#include <numbers>

#include "absl/strings/str_format.h"
#include "core/geometry/pose.h"

namespace posestream::core {

namespace {

// How far the left ankle is ahead of the right (mm), along the horizontal
// forward axis of the truth's hips (z x (left to right hip)).
double LeftFootAhead(const Joints& j, const Eigen::Vector2d& forward) {
  return (j.col(kLAnkle) - j.col(kRAnkle)).head<2>().dot(forward);
}

}  // namespace

FrameMeasures MeasureFrame(const Joints& est, const Joints& truth) {
  FrameMeasures m;
  double sum = 0, world = (est.col(kPelvis) - truth.col(kPelvis)).norm();
  for (int j = 1; j < kNumJoints; ++j) {
    const double e =
        ((est.col(j) - est.col(kPelvis)) - (truth.col(j) - truth.col(kPelvis)))
            .norm();
    m.per_joint[j - 1] = e;
    sum += e;
    m.max_joint_error = std::max(m.max_joint_error, e);
    world += (est.col(j) - truth.col(j)).norm();
  }
  m.joint_error = sum / (kNumJoints - 1);
  m.position_error = (est.col(kPelvis) - truth.col(kPelvis)).norm();
  m.mpjpe = world / kNumJoints;
  const Eigen::Vector2d hips =
      (truth.col(kRHip) - truth.col(kLHip)).head<2>();
  if (hips.norm() > 1) {
    const Eigen::Vector2d forward = Eigen::Vector2d(-hips.y(), hips.x()) /
                                    hips.norm();
    const double t = LeftFootAhead(truth, forward);
    m.leg_phase_known = std::abs(t) > kLegPhaseStrideMm;
    m.leg_phase_agrees = m.leg_phase_known && t * LeftFootAhead(est, forward) > 0;
  }
  const absl::StatusOr<PoseState> a = StateFromJoints(est),
                                  b = StateFromJoints(truth);
  if (a.ok() && b.ok()) {
    for (int k = 0; k < 3; ++k) {
      m.rotation_error_deg[k] =
          std::abs(WrapAngle(a->orientation[k] - b->orientation[k])) * 180 /
          std::numbers::pi;
    }
  } else {
    m.rotation_error_deg.setConstant(std::nan(""));
  }
  return m;
}

double MetricsAccumulator::LegPhaseAgreement(int* known) const {
  int n = 0, agree = 0;
  for (const FrameMeasures& f : frames_) {
    n += f.leg_phase_known;
    agree += f.leg_phase_agrees;
  }
  if (known) *known = n;
  return n ? static_cast<double>(agree) / n : 1.0;
}

std::string MeanStdJson(const MeanStd& m) {
  return absl::StrFormat("{\"mean\": %.3f, \"std\": %.3f}", m.mean, m.std);
}

template <typename F>
MeanStd MetricsAccumulator::Summarise(F&& value) const {
  MeanStd r;
  int n = 0;
  for (const FrameMeasures& f : frames_) {
    const double v = value(f);
    if (!std::isfinite(v)) continue;
    r.mean += v;
    ++n;
  }
  if (n == 0) return r;
  r.mean /= n;
  for (const FrameMeasures& f : frames_) {
    const double v = value(f);
    if (std::isfinite(v)) r.std += (v - r.mean) * (v - r.mean);
  }
  r.std = std::sqrt(r.std / n);
  return r;
}

MeanStd MetricsAccumulator::JointError() const {
  return Summarise([](const FrameMeasures& f) { return f.joint_error; });
}
MeanStd MetricsAccumulator::MaxJointError() const {
  return Summarise([](const FrameMeasures& f) { return f.max_joint_error; });
}
MeanStd MetricsAccumulator::PositionError() const {
  return Summarise([](const FrameMeasures& f) { return f.position_error; });
}
MeanStd MetricsAccumulator::Mpjpe() const {
  return Summarise([](const FrameMeasures& f) { return f.mpjpe; });
}
std::array<MeanStd, 3> MetricsAccumulator::RotationErrorDeg() const {
  std::array<MeanStd, 3> r;
  for (int k = 0; k < 3; ++k)
    r[k] = Summarise(
        [k](const FrameMeasures& f) { return f.rotation_error_deg[k]; });
  return r;
}
std::array<MeanStd, kNumJoints - 1> MetricsAccumulator::PerJoint() const {
  std::array<MeanStd, kNumJoints - 1> r;
  for (int j = 0; j < kNumJoints - 1; ++j)
    r[j] = Summarise([j](const FrameMeasures& f) { return f.per_joint[j]; });
  return r;
}

int MetricsAccumulator::LongestRunAbove(double mm) const {
  int longest = 0, run = 0;
  for (const FrameMeasures& f : frames_) {
    run = f.joint_error > mm ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  return longest;
}

}  // namespace posestream::core
