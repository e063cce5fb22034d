#include "core/tracking/motion_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "absl/strings/str_format.h"
#include "core/support/random.h"
#include "core/tracking/metrics.h"
#include "core/tracking/representation_floor.h"
#include "core/synth/synth_motion.h"

namespace posestream::core {
namespace {

// A walk whose pelvis and heading follow known processes: constant velocity
// with Gaussian acceleration noise, and a heading turning at a known rate with
// noise.
PoseSequence KnownMotion(int frames, double sigma_acc, double mu_turn,
                         double sigma_turn, uint64_t seed) {
  WalkOptions w;
  w.frames = frames;
  w.seed = seed;
  const auto walk = *GenerateWalk(w, SynthBody{});
  Rng rng(seed + 100);
  PoseSequence seq;
  Eigen::Vector2d pos(0, 0), vel(12, -7);
  double heading = 0.3;
  for (int f = 0; f < frames; ++f) {
    PoseState s = *StateFromJoints(walk[f].joints);
    vel += sigma_acc * Eigen::Vector2d(rng.Normal(), rng.Normal());
    pos += vel;
    heading += mu_turn + sigma_turn * rng.Normal();
    s.root.head<2>() = pos;
    s.orientation.z() = heading;
    seq.Append(f, JointsFromState(s));
  }
  return seq;
}

TEST(MotionModelTest, LearnsTheDynamicsOfKnownMotion) {
  const PoseSequence seq = KnownMotion(3000, 2.0, 0.012, 0.003, 4);
  absl::StatusOr<MotionModel> m = TrainMotionModel({seq});
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_NEAR(m->dynamics.sigma_rx, 2.0, 0.1);
  EXPECT_NEAR(m->dynamics.sigma_ry, 2.0, 0.1);
  EXPECT_NEAR(m->dynamics.mu_oz, 0.012, 0.0003);
  EXPECT_NEAR(m->dynamics.sigma_oz, 0.003, 0.0003);
  // PCA: the 95 % rule, orthonormal basis, bounds at 3 sigma.
  EXPECT_GE(m->explained_variance, 0.95);
  EXPECT_TRUE((m->basis.transpose() * m->basis).isIdentity(1e-9));
  EXPECT_NEAR(m->g_bound[0], 3 * std::sqrt(m->eigenvalues[0]), 1e-9);
  EXPECT_GE(m->dims(), 1);
}

TEST(MotionModelTest, GapsSplitTheRunsOfTheDynamics) {
  // Two runs far apart: a jump across the gap must not count as an
  // acceleration.
  PoseSequence a = KnownMotion(400, 1.0, 0.01, 0.001, 5);
  PoseSequence gapped;
  for (std::size_t i = 0; i < a.size(); ++i) {
    Joints j = a.poses[i];
    if (i >= 200) j.row(0).array() += 5000;  // teleport after the gap
    gapped.Append(a.frames[i] + (i >= 200 ? 50 : 0), j);
  }
  const MotionModel m = *TrainMotionModel({gapped});
  EXPECT_LT(m.dynamics.sigma_rx, 1.2);
}

TEST(MotionModelTest, ReconstructsTrainingPoses) {
  const PoseSequence seq = KnownMotion(600, 1.0, 0.01, 0.001, 6);
  const MotionModel m = *TrainMotionModel({seq});
  double worst = 0, sum = 0;
  for (const Joints& j : seq.poses) {
    const PoseState s = *StateFromJoints(j);
    Eigen::VectorXd g = m.Coefficients(s.local);
    const LocalJoints diff = m.Reconstruct(g) - s.local;
    const Eigen::RowVectorXd err = diff.colwise().norm();
    worst = std::max(worst, err.maxCoeff());
    sum += err.mean();
  }
  // mm: keeping 95 % of the variance leaves about a centimetre on average.
  EXPECT_LT(sum / seq.size(), 20);
  EXPECT_LT(worst, 120);
}

TEST(MotionModelTest, OneJointIsItsColumnOfTheWholeReconstruction) {
  // The filter builds a candidate's ankles and head first and the rest only
  // if they pass; its answers stay the same only if the bits are the same.
  const PoseSequence seq = KnownMotion(600, 1.0, 0.01, 0.001, 6);
  for (const int components : {3, 7, 14}) {
    TrainOptions o;
    o.components = components;
    const MotionModel m = *TrainMotionModel({seq}, o);
    Rng rng(components);
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::VectorXd g(m.dims());
      for (int k = 0; k < m.dims(); ++k)
        g[k] = rng.Uniform(-m.g_bound[k], m.g_bound[k]);
      const LocalJoints whole = m.Reconstruct(g);
      for (int j = 1; j < kNumJoints; ++j) {
        const Eigen::Vector3d one = m.ReconstructJoint(g, j);
        ASSERT_EQ(one.x(), whole(0, j - 1)) << "joint " << j;
        ASSERT_EQ(one.y(), whole(1, j - 1)) << "joint " << j;
        ASSERT_EQ(one.z(), whole(2, j - 1)) << "joint " << j;
      }
    }
  }
}

TEST(MotionModelTest, AFixedComponentCountOverridesTheVarianceRule) {
  const PoseSequence seq = KnownMotion(600, 1.0, 0.01, 0.001, 6);
  TrainOptions o;
  o.components = 9;
  const MotionModel m = *TrainMotionModel({seq}, o);
  EXPECT_EQ(m.dims(), 9);
  EXPECT_GT(m.explained_variance, 0.95);
  o.components = 43;
  EXPECT_FALSE(TrainMotionModel({seq}, o).ok());
}

// More components leave less of the truth unexpressed, and the floor is
// measured with the true root and orientation: an expressible pose is its own
// best pose.
TEST(MotionModelTest, TheRepresentationFloorFallsWithMoreComponents) {
  const PoseSequence train = KnownMotion(600, 1.0, 0.01, 0.001, 6);
  const PoseSequence test = KnownMotion(200, 1.0, -0.02, 0.002, 7);
  double floor[2] = {0, 0};
  const int counts[2] = {2, 12};
  for (int c = 0; c < 2; ++c) {
    TrainOptions o;
    o.components = counts[c];
    const MotionModel m = *TrainMotionModel({train}, o);
    for (const Joints& truth : test.poses)
      floor[c] += MeasureFrame(*BestExpressiblePose(m, truth), truth).joint_error;
    floor[c] /= test.size();
  }
  EXPECT_GT(floor[0], 2 * floor[1]);
  EXPECT_GT(floor[1], 0);

  const MotionModel m = *TrainMotionModel({train});
  PoseState s = *StateFromJoints(test.poses[50]);
  s.local = m.Reconstruct(Eigen::VectorXd::Constant(m.dims(), 1.0));
  const Joints expressible = JointsFromState(s);
  const Joints best = *BestExpressiblePose(m, expressible);
  EXPECT_LT((best - expressible).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(MotionModelTest, FileRoundTripsAndRefusesDamage) {
  const MotionModel m =
      *TrainMotionModel({KnownMotion(300, 1.0, 0.01, 0.001, 7)});
  const std::string text = SerializeMotionModel(m);
  absl::StatusOr<MotionModel> back = ParseMotionModel(text);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->mean, m.mean);
  EXPECT_EQ(back->basis, m.basis);
  EXPECT_EQ(back->dynamics.sigma_g, m.dynamics.sigma_g);
  EXPECT_EQ(back->sample_g, m.sample_g);
  EXPECT_EQ(back->dynamics.travel_heading_offset,
            m.dynamics.travel_heading_offset);
  EXPECT_EQ(back->dynamics.travel_heading_agreement,
            m.dynamics.travel_heading_agreement);
  EXPECT_EQ(SerializeMotionModel(*back), text);

  auto message = [](const std::string& t) {
    return std::string(ParseMotionModel(t).status().message());
  };
  EXPECT_NE(message("hello").find("not a motion model"), std::string::npos);
  EXPECT_NE(message(text.substr(0, text.size() / 2)).find("truncated"),
            std::string::npos);
  std::string flipped = text;
  flipped[text.find("mean ") + 10] ^= 1;
  EXPECT_NE(message(flipped).find("checksum mismatch"), std::string::npos);
  std::string v2 = text;
  v2.replace(v2.find(" 1\n"), 3, " 2\n");
  EXPECT_FALSE(ParseMotionModel(v2).ok());
  EXPECT_EQ(LoadMotionModel("/nonexistent.model").status().code(),
            absl::StatusCode::kNotFound);
  const std::string path = testing::TempDir() + "/m.model";
  ASSERT_TRUE(SaveMotionModel(path, m).ok());
  EXPECT_TRUE(LoadMotionModel(path).ok());
  EXPECT_FALSE(LoadMotionModel(path, 100).ok());  // over the size limit
}

// The file's checksum line, FNV-1a (64 bits) of everything before it, as
// the format defines it; to write a file of an older version by hand.
std::string WithChecksum(const std::string& body) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : body) h = (h ^ c) * 0x100000001b3ull;
  return body + absl::StrFormat("checksum %016x\n", h);
}

// The model's file without the line of one section, as a version before that
// section would have written it; "" if there is no such line.
std::string WithoutSection(const MotionModel& m, const std::string& section) {
  std::string text = SerializeMotionModel(m);
  text.erase(text.rfind("checksum "));
  const std::size_t line = text.find(section + " ");
  if (line == std::string::npos) return "";
  text.erase(line, text.find('\n', line) + 1 - line);
  return WithChecksum(text);
}

TEST(MotionModelTest, AModelWithoutTheTravelHeadingStillLoads) {
  MotionModel m = *TrainMotionModel({KnownMotion(300, 1.0, 0.01, 0.001, 7)});
  absl::StatusOr<MotionModel> old =
      ParseMotionModel(WithoutSection(m, "travel_heading"));
  ASSERT_TRUE(old.ok()) << old.status();
  EXPECT_EQ(old->dynamics.travel_heading_agreement, 0);

  m.dynamics.travel_heading_agreement = 1.5;
  EXPECT_NE(m.Validate().message().find("agreement"), std::string::npos);
}

// The balance bound is the training poses' largest pelvis offset, kept in the
// file; a file without it (trained before session 11) loads with 0, which
// turns the filter's test off.
TEST(MotionModelTest, LearnsHowFarThePelvisStandsOffTheFeet) {
  const PoseSequence motion = KnownMotion(300, 1.0, 0.01, 0.001, 7);
  const MotionModel m = *TrainMotionModel({motion});
  double largest = 0;
  for (const Joints& j : motion.poses)
    largest = std::max(largest, PelvisOffsetFromFeet(j));
  EXPECT_GT(largest, 0);
  EXPECT_EQ(m.max_pelvis_offset_mm, largest);
  EXPECT_EQ(ParseMotionModel(SerializeMotionModel(m))->max_pelvis_offset_mm,
            largest);
  absl::StatusOr<MotionModel> old =
      ParseMotionModel(WithoutSection(m, "pelvis_offset"));
  ASSERT_TRUE(old.ok()) << old.status();
  EXPECT_EQ(old->max_pelvis_offset_mm, 0);
  MotionModel bad = m;
  bad.max_pelvis_offset_mm = -1;
  EXPECT_NE(bad.Validate().message().find("pelvis offset"), std::string::npos);
}

TEST(MotionModelTest, RefusesTooLittleData) {
  PoseSequence tiny = KnownMotion(5, 1.0, 0.01, 0.001, 8);
  EXPECT_FALSE(TrainMotionModel({tiny}).ok());
  TrainOptions bad;
  bad.variance_to_keep = 2;
  EXPECT_FALSE(
      TrainMotionModel({KnownMotion(100, 1.0, 0.01, 0.001, 8)}, bad).ok());
}

}  // namespace
}  // namespace posestream::core
