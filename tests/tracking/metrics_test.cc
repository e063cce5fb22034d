#include "core/tracking/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/pose.h"
#include "core/synth/synth_motion.h"

namespace posestream::core {
namespace {

Joints APose() {
  WalkOptions w;
  w.frames = 1;
  return (*GenerateWalk(w, SynthBody{}))[0].joints;
}

TEST(MetricsTest, ATranslationIsPositionErrorOnly) {
  const Joints truth = APose();
  Joints est = truth;
  est.colwise() += Eigen::Vector3d(30, 40, 0);
  const FrameMeasures m = MeasureFrame(est, truth);
  EXPECT_NEAR(m.position_error, 50, 1e-9);
  EXPECT_NEAR(m.mpjpe, 50, 1e-9);
  EXPECT_NEAR(m.joint_error, 0, 1e-9);
  EXPECT_NEAR(m.max_joint_error, 0, 1e-9);
  EXPECT_NEAR(m.rotation_error_deg.norm(), 0, 1e-9);
}

TEST(MetricsTest, OneJointOffByTenCentimetres) {
  const Joints truth = APose();
  Joints est = truth;
  est.col(kHead) += Eigen::Vector3d(0, 60, 80);  // 100 mm
  const FrameMeasures m = MeasureFrame(est, truth);
  EXPECT_NEAR(m.joint_error, 100.0 / 14, 1e-9);
  EXPECT_NEAR(m.max_joint_error, 100, 1e-9);
  EXPECT_NEAR(m.per_joint[kHead - 1], 100, 1e-9);
  EXPECT_NEAR(m.mpjpe, 100.0 / 15, 1e-9);
  EXPECT_NEAR(m.position_error, 0, 1e-12);
}

TEST(MetricsTest, ATurnIsHeadingErrorAndJointError) {
  const Joints truth = APose();
  const Eigen::Matrix3d turn = RotationFromOrientation({0, 0, 10 * M_PI / 180});
  Joints est;
  for (int j = 0; j < kNumJoints; ++j)
    est.col(j) = turn * (truth.col(j) - truth.col(0)) + truth.col(0);
  const FrameMeasures m = MeasureFrame(est, truth);
  EXPECT_NEAR(m.rotation_error_deg.z(), 10, 1e-6);
  EXPECT_NEAR(m.rotation_error_deg.x(), 0, 1e-6);
  EXPECT_GT(m.joint_error,
            10);  // pelvis-relative errors include orientation (paper Table 1)
  // Each joint moves by 2 r sin(5°) for its distance r from the vertical axis
  // through the pelvis.
  const int j = kHead;
  const double r = (truth.col(j) - truth.col(0)).head<2>().norm();
  EXPECT_NEAR(m.per_joint[j - 1], 2 * r * std::sin(5 * M_PI / 180), 1e-6);
}

TEST(MetricsTest, SummariesAndRuns) {
  MetricsAccumulator acc;
  for (double e : {10.0, 200.0, 200.0, 30.0, 160.0, 170.0, 180.0, 20.0}) {
    FrameMeasures m;
    m.joint_error = e;
    acc.Add(m);
  }
  EXPECT_NEAR(acc.JointError().mean, 121.25, 1e-9);
  EXPECT_EQ(acc.LongestRunAbove(150), 3);
  EXPECT_EQ(acc.LongestRunAbove(250), 0);
  FrameMeasures nan;
  nan.rotation_error_deg.setConstant(std::nan(""));
  acc.Add(nan);
  EXPECT_TRUE(std::isfinite(
      acc.RotationErrorDeg()[0].mean));  // non-finite frames are left out
}

// The estimate with the feet swapped along the walk: the phase is known in
// a frame with a long stride, and disagrees; a standing pose has none.
TEST(MetricsTest, TellsASwappedLegPhase) {
  WalkOptions w;
  w.frames = 120;
  const std::vector<WalkFrame> walk = *GenerateWalk(w, SynthBody{});
  MetricsAccumulator right, swapped;
  for (const WalkFrame& f : walk) {
    Joints est = f.joints;
    right.Add(MeasureFrame(est, f.joints));
    // Mirror the ankles about the pelvis along the walking direction.
    const Eigen::Vector3d mid = 0.5 * (est.col(kLAnkle) + est.col(kRAnkle));
    est.col(kLAnkle).swap(est.col(kRAnkle));
    const Eigen::Vector3d shift = mid - 0.5 * (est.col(kLAnkle) + est.col(kRAnkle));
    est.col(kLAnkle) += shift;
    est.col(kRAnkle) += shift;
    swapped.Add(MeasureFrame(est, f.joints));
  }
  int known = 0;
  EXPECT_EQ(right.LegPhaseAgreement(&known), 1.0);
  EXPECT_GT(known, 20);
  EXPECT_LT(swapped.LegPhaseAgreement(), 0.05);

  Joints standing = walk[0].joints;
  standing.col(kRAnkle) = standing.col(kLAnkle);
  EXPECT_FALSE(MeasureFrame(standing, standing).leg_phase_known);
}

}  // namespace
}  // namespace posestream::core
