#include "core/formats/pose_audit.h"

#include <gtest/gtest.h>

#include "core/synth/synth_motion.h"

namespace posestream::core {
namespace {

PoseSequence Walk(int frames) {
  WalkOptions w;
  w.frames = frames;
  w.seed = 3;
  PoseSequence seq;
  const std::vector<WalkFrame> walk = *GenerateWalk(w, SynthBody{});
  for (int f = 0; f < frames; ++f) seq.Append(f, walk[f].joints);
  return seq;
}

// HumanEva-I S3's fault: the head marker on the chest, in most frames.
PoseSequence HeadOnChest(const PoseSequence& truth, int every_nth_good) {
  PoseSequence bad = truth;
  for (std::size_t i = 0; i < bad.size(); ++i) {
    if (i % every_nth_good == 0) continue;
    Joints& p = bad.poses[i];
    p.col(kHead) = 0.7 * p.col(kThorax) + 0.3 * p.col(kPelvis);
  }
  return bad;
}

TEST(PoseAuditTest, ASoundWalkPasses) {
  const PoseAudit audit = AuditPoses(Walk(300));
  EXPECT_EQ(audit.frames_checked, 300);
  EXPECT_TRUE(audit.faults.empty()) << audit.faults.front().what;
}

TEST(PoseAuditTest, FindsTheHeadOnTheChestAndRebuildsIt) {
  const PoseSequence truth = Walk(300);
  PoseSequence poses = HeadOnChest(truth, 4);  // 3 of 4 frames corrupt
  const PoseAudit audit = AuditPoses(poses);
  EXPECT_EQ(audit.frames_failing, 225);
  for (const PoseFault& f : audit.faults) {
    EXPECT_EQ(f.joint, kHead) << f.what;
    EXPECT_NE(f.frame % 4, 0) << f.what;
  }
  EXPECT_NE(audit.faults.front().what.find("above the thorax"),
            std::string::npos);
  std::vector<PoseFault> left;
  EXPECT_EQ(RepairPoses(&poses, audit, &left), 225);
  EXPECT_TRUE(left.empty());
  EXPECT_TRUE(AuditPoses(poses).faults.empty());
  // Rebuilt with the median offset in body axes: near the true head, not on
  // it (the head nods as the person walks).
  double worst = 0;
  for (std::size_t i = 0; i < poses.size(); ++i)
    worst = std::max(
        worst, (poses.poses[i].col(kHead) - truth.poses[i].col(kHead)).norm());
  EXPECT_LT(worst, 40);  // mm
}

TEST(PoseAuditTest, FindsAStretchedBoneAndAJump) {
  PoseSequence poses = Walk(200);
  poses.poses[50].col(kLWrist) += Eigen::Vector3d(0, 0, -180);  // forearm +
  poses.poses[120].col(kRAnkle) += Eigen::Vector3d(400, 0, 0);
  const PoseAudit audit = AuditPoses(poses);
  ASSERT_EQ(audit.frames_failing, 2);
  EXPECT_EQ(audit.faults[0].frame, 50);
  EXPECT_EQ(audit.faults[0].joint, kLWrist);
  EXPECT_NE(audit.faults[0].what.find("lelbow-lwrist"), std::string::npos)
      << audit.faults[0].what;
  bool ankle = false;
  for (const PoseFault& f : audit.faults)
    ankle = ankle || (f.frame == 120 && f.joint == kRAnkle);
  EXPECT_TRUE(ankle);
}

TEST(PoseAuditTest, AJointSoundInNoFrameIsNotInvented) {
  PoseSequence poses = HeadOnChest(Walk(50), 1000);  // all but frame 0
  poses.poses[0].col(kHead) = poses.poses[0].col(kThorax);
  const PoseAudit audit = AuditPoses(poses);
  EXPECT_EQ(audit.frames_failing, 50);
  std::vector<PoseFault> left;
  EXPECT_EQ(RepairPoses(&poses, audit, &left), 0);
  EXPECT_EQ(left.size(), 50u);
}

}  // namespace
}  // namespace posestream::core
