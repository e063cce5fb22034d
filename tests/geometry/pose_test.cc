#include "core/geometry/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/support/random.h"
#include "core/synth/synth_motion.h"

namespace posestream::core {
namespace {

TEST(PoseTest, OrientationRoundTrips) {
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d o(rng.Uniform(-1.2, 1.2), rng.Uniform(-1.4, 1.4),
                            rng.Uniform(-3.1, 3.1));
    const Eigen::Vector3d back =
        OrientationFromRotation(RotationFromOrientation(o));
    EXPECT_NEAR((back - o).norm(), 0, 1e-9) << o.transpose();
  }
}

TEST(PoseTest, JointsToStateToJointsOnAWalk) {
  WalkOptions options;
  options.frames = 300;
  absl::StatusOr<std::vector<WalkFrame>> walk =
      GenerateWalk(options, SynthBody{});
  ASSERT_TRUE(walk.ok());
  double worst = 0;
  for (const WalkFrame& f : *walk) {
    absl::StatusOr<PoseState> s = StateFromJoints(f.joints);
    ASSERT_TRUE(s.ok()) << s.status();
    worst = std::max(
        worst, (JointsFromState(*s) - f.joints).colwise().norm().maxCoeff());
    // Upright walking: small tilts, the heading is the free angle.
    EXPECT_LT(std::abs(s->orientation.x()), 0.3);
    EXPECT_LT(std::abs(s->orientation.y()), 0.3);
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(PoseTest, BodyFrameOfAnUprightPoseFacingY) {
  Joints j = Joints::Zero();
  j.col(kPelvis) = Eigen::Vector3d(100, 200, 900);
  j.col(kThorax) = j.col(kPelvis) + Eigen::Vector3d(0, 0, 500);
  j.col(kLHip) = j.col(kPelvis) + Eigen::Vector3d(-100, 0, 0);
  j.col(kRHip) = j.col(kPelvis) + Eigen::Vector3d(100, 0, 0);
  absl::StatusOr<Eigen::Matrix3d> frame = BodyFrame(j);
  ASSERT_TRUE(frame.ok());
  EXPECT_TRUE(frame->isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  absl::StatusOr<PoseState> s = StateFromJoints(j);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->orientation.norm(), 0, 1e-12);
  EXPECT_NEAR((s->local.col(kThorax - 1) - Eigen::Vector3d(0, 0, 500)).norm(),
              0, 1e-9);
}

TEST(PoseTest, RotatingThePoseChangesOnlyTheHeading) {
  WalkOptions options;
  options.frames = 1;
  const Joints j = (*GenerateWalk(options, SynthBody{}))[0].joints;
  const PoseState s = *StateFromJoints(j);
  const Eigen::Matrix3d turn = RotationFromOrientation({0, 0, 0.7});
  Joints turned;
  for (int k = 0; k < kNumJoints; ++k)
    turned.col(k) = turn * (j.col(k) - j.col(0)) + j.col(0);
  const PoseState t = *StateFromJoints(turned);
  EXPECT_NEAR(WrapAngle(t.orientation.z() - s.orientation.z()), 0.7, 1e-9);
  EXPECT_NEAR((t.local - s.local).cwiseAbs().maxCoeff(), 0, 1e-9);
}

TEST(PoseTest, DegeneratePosesAreRefused) {
  Joints j = Joints::Zero();
  EXPECT_FALSE(StateFromJoints(j).ok());
  j.col(kThorax) = Eigen::Vector3d(0, 0, 500);
  j.col(kLHip) = Eigen::Vector3d(0, 0, -100);
  j.col(kRHip) = Eigen::Vector3d(0, 0, 100);
  EXPECT_FALSE(StateFromJoints(j).ok());
  j(0, 3) = std::nan("");
  EXPECT_FALSE(StateFromJoints(j).ok());
}

// On the floor only: the pelvis over the segment between the ankles is 0 off
// it whatever its height; beside the segment, the distance to it; beyond an
// end, the distance to that ankle.
TEST(PoseTest, PelvisOffsetFromFeetIsTheFloorDistanceToTheAnkleSegment) {
  Joints j = Joints::Zero();
  j.col(kLAnkle) << 0, 0, 80;
  j.col(kRAnkle) << 400, 0, 120;
  j.col(kPelvis) << 150, 0, 950;
  EXPECT_NEAR(PelvisOffsetFromFeet(j), 0, 1e-12);
  j.col(kPelvis) << 150, -60, 950;
  EXPECT_NEAR(PelvisOffsetFromFeet(j), 60, 1e-12);
  j.col(kPelvis) << 700, 400, 950;
  EXPECT_NEAR(PelvisOffsetFromFeet(j), 500, 1e-12);
  j.col(kRAnkle) = j.col(kLAnkle);  // feet together: the distance to them
  j.col(kPelvis) << 30, 40, 900;
  EXPECT_NEAR(PelvisOffsetFromFeet(j), 50, 1e-12);
}

TEST(PoseTest, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * std::numbers::pi / 2), std::numbers::pi / 2,
              1e-12);
  EXPECT_NEAR(WrapAngle(0.25), 0.25, 1e-15);
}

}  // namespace
}  // namespace posestream::core
