#ifndef POSESTREAM_CORE_TRACKING_METRICS_H_
#define POSESTREAM_CORE_TRACKING_METRICS_H_

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/geometry/skeleton.h"

namespace posestream::core {

// The error measures of DESIGN §5 for one frame; estimated and true joints in
// world mm.
struct FrameMeasures {
  double joint_error =
      0;  // mean over the 14 non-root joints, pelvis-relative, mm
  double max_joint_error = 0;  // the largest of those 14, mm
  double position_error = 0;   // pelvis distance, mm
  Eigen::Vector3d rotation_error_deg =
      Eigen::Vector3d::Zero();  // |Δox|, |Δoy|, |Δoz| wrapped, degrees
  double mpjpe = 0;  // mean over all 15 joints of the world distance, mm
  std::array<double, kNumJoints - 1>
      per_joint{};  // pelvis-relative error of joints 1..14, mm
  // The leg phase: in a frame whose true feet are more than
  // kLegPhaseStrideMm apart along the body's forward axis, whether the
  // estimate has the same foot ahead. One camera barely tells "left foot
  // ahead" from "right foot ahead" (they differ in depth), and a swapped
  // phase costs about 100 mm of joint error with everything else right.
  bool leg_phase_known = false;
  bool leg_phase_agrees = false;
};

inline constexpr double kLegPhaseStrideMm = 250;

FrameMeasures MeasureFrame(const Joints& estimate, const Joints& truth);

struct MeanStd {
  double mean = 0, std = 0;
};

// {"mean": m, "std": s}, three decimals, for metrics.json files.
std::string MeanStdJson(const MeanStd& m);

// Mean and standard deviation over frames of every measure.
class MetricsAccumulator {
 public:
  void Add(const FrameMeasures& m) { frames_.push_back(m); }
  std::size_t count() const { return frames_.size(); }
  const std::vector<FrameMeasures>& frames() const { return frames_; }
  MeanStd JointError() const;
  MeanStd MaxJointError() const;
  MeanStd PositionError() const;
  MeanStd Mpjpe() const;
  std::array<MeanStd, 3> RotationErrorDeg() const;
  std::array<MeanStd, kNumJoints - 1> PerJoint() const;
  // The longest run of consecutive measured frames whose joint error exceeds
  // `mm`.
  int LongestRunAbove(double mm) const;
  // The share of the frames whose leg phase is known in which the estimate's
  // agrees (1 when no frame's is known), and how many frames were known.
  double LegPhaseAgreement(int* known = nullptr) const;

 private:
  template <typename F>
  MeanStd Summarise(F&& value) const;
  std::vector<FrameMeasures> frames_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_METRICS_H_
