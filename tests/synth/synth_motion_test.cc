#include "core/synth/synth_motion.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace posestream::core {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

std::vector<WalkFrame> Walk(int frames, uint64_t seed = 5) {
  WalkOptions o;
  o.frames = frames;
  o.seed = seed;
  absl::StatusOr<std::vector<WalkFrame>> w = GenerateWalk(o, SynthBody{});
  EXPECT_TRUE(w.ok()) << w.status();
  return w.value_or(std::vector<WalkFrame>{});
}

TEST(SynthMotionTest, WalksAtHumanSpeedAroundTheEllipse) {
  const auto walk = Walk(1200);
  const double fps = 60;
  double path = 0;
  for (std::size_t f = 1; f < walk.size(); ++f) {
    path += (walk[f].joints.col(kPelvis) - walk[f - 1].joints.col(kPelvis))
                .head<2>()
                .norm();
  }
  const double speed = path / ((walk.size() - 1) / fps);  // mm/s, includes sway
  EXPECT_GT(speed, 1200);
  EXPECT_LT(speed, 1550);
  for (const WalkFrame& f : walk) {
    const Eigen::Vector3d p = f.joints.col(kPelvis);
    const double e = std::pow(p.x() / 1400, 2) + std::pow(p.y() / 900, 2);
    EXPECT_NEAR(e, 1.0, 0.1);
  }
}

TEST(SynthMotionTest, BonesAreRigidAndTheLowerFootIsOnTheFloor) {
  const auto walk = Walk(400);
  const SynthBody body;
  for (const WalkFrame& f : walk) {
    const auto& j = f.joints;
    EXPECT_NEAR((j.col(kLKnee) - j.col(kLHip)).norm(), body.thigh, 1e-6);
    EXPECT_NEAR((j.col(kRAnkle) - j.col(kRKnee)).norm(), body.shank, 1e-6);
    EXPECT_NEAR((j.col(kLElbow) - j.col(kLShoulder)).norm(), body.upper_arm,
                1e-6);
    EXPECT_NEAR((j.col(kRWrist) - j.col(kRElbow)).norm(), body.forearm, 1e-6);
    const double lowest =
        std::min({f.toe[0].z(), f.toe[1].z(), f.heel[0].z(), f.heel[1].z()});
    EXPECT_NEAR(lowest, 0, 1e-6);
    EXPECT_GT(j.row(2).minCoeff(), 0);
  }
}

TEST(SynthMotionTest, GaitHasKneeFlexionArmCounterSwingAndBob) {
  const auto walk = Walk(600);
  double max_knee = 0, min_pelvis_z = 1e9, max_pelvis_z = -1e9, arm_leg = 0;
  for (const WalkFrame& f : walk) {
    const auto& j = f.joints;
    const Eigen::Vector3d thigh = j.col(kRKnee) - j.col(kRHip),
                          shank = j.col(kRAnkle) - j.col(kRKnee);
    max_knee = std::max(max_knee,
                        std::acos(thigh.normalized().dot(shank.normalized())));
    min_pelvis_z = std::min(min_pelvis_z, j(2, kPelvis));
    max_pelvis_z = std::max(max_pelvis_z, j(2, kPelvis));
    // Forward direction from the hips.
    const Eigen::Vector3d right = (j.col(kRHip) - j.col(kLHip)).normalized();
    const Eigen::Vector3d forward =
        Eigen::Vector3d::UnitZ().cross(right).normalized();
    arm_leg += forward.dot(j.col(kRWrist) - j.col(kRShoulder)) *
               forward.dot(j.col(kRAnkle) - j.col(kRHip));
  }
  EXPECT_GT(max_knee, 45 * kDeg);
  EXPECT_LT(max_knee, 80 * kDeg);
  EXPECT_GT(max_pelvis_z - min_pelvis_z, 15);  // mm of bob
  EXPECT_LT(max_pelvis_z - min_pelvis_z, 80);
  EXPECT_LT(arm_leg,
            0);  // the right arm swings back when the right leg is forward
}

TEST(SynthMotionTest, DeterministicForASeedAndVariesBetweenSeeds) {
  const auto a = Walk(200, 9), b = Walk(200, 9), c = Walk(200, 10);
  for (std::size_t f = 0; f < a.size(); ++f)
    EXPECT_TRUE(a[f].joints == b[f].joints);
  EXPECT_GT((a[100].joints - c[100].joints).norm(), 1.0);
}

TEST(SynthMotionTest, CyclesVary) {
  // Peak knee flexion per gait cycle differs from cycle to cycle.
  const auto walk = Walk(1200);
  std::vector<double> peaks;
  double peak = 0;
  for (std::size_t f = 1; f < walk.size(); ++f) {
    const auto& j = walk[f].joints;
    const Eigen::Vector3d thigh = j.col(kLKnee) - j.col(kLHip),
                          shank = j.col(kLAnkle) - j.col(kLKnee);
    peak =
        std::max(peak, std::acos(thigh.normalized().dot(shank.normalized())));
    if (walk[f].gait_phase < walk[f - 1].gait_phase) {
      peaks.push_back(peak);
      peak = 0;
    }
  }
  ASSERT_GE(peaks.size(), 4u);
  const double spread = *std::max_element(peaks.begin() + 1, peaks.end()) -
                        *std::min_element(peaks.begin() + 1, peaks.end());
  EXPECT_GT(spread, 1 * kDeg);
}

TEST(SynthMotionTest, RefusesBadOptions) {
  WalkOptions o;
  o.frames = 0;
  EXPECT_FALSE(GenerateWalk(o, SynthBody{}).ok());
  o = WalkOptions{};
  o.speed = 1e9;
  EXPECT_FALSE(GenerateWalk(o, SynthBody{}).ok());
}

}  // namespace
}  // namespace posestream::core
