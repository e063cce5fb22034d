#include "core/tracking/likelihood.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "core/synth/synth_motion.h"
#include "tests/test_cameras.h"

namespace posestream::core {
namespace {

class LikelihoodTest : public testing::Test {
 protected:
  void SetUp() override {
    WalkOptions w;
    w.frames = 1;
    pose_ = (*GenerateWalk(w, SynthBody{}))[0].joints;
    camera_ = FrontCamera(pose_.col(kPelvis), 4500, 760, 320.3, 240.2);
    shape_ = BodyShape::ForHeight(1750);
    bounds_ = JointBounds{0.0, 0.12, 0.88, 1.0, "test"};
    lik_ = *Likelihood::Create({}, *camera_, shape_, bounds_, 0.25);
  }

  // Evidence whose silhouette is the body model itself (rendered at full and
  // quarter scale). A renderer drawing exactly as the likelihood's does.
  std::unique_ptr<BodyRenderer> SameRenderer() {
    BodyRenderer::Options o;
    o.outline = lik_->options().outline;
    o.ring_points = lik_->options().ring_points;
    o.tangent_widen = lik_->options().tangent_widen;
    return *BodyRenderer::Create(o);
  }

  ImageEvidence EvidenceOf(const Joints& pose, float distance = 15) {
    auto renderer = SameRenderer();
    RenderedBody full, small;
    EXPECT_TRUE(renderer->Render(pose, shape_, *camera_, &full).ok());
    EXPECT_TRUE(
        renderer->Render(pose, shape_, camera_->Scaled(0.25), &small).ok());
    ImageEvidence e;
    e.has_person = true;
    e.silhouette = full.mask.ToMat();
    e.bounds = full.bounds;
    cv::dilate(e.silhouette, e.dilated,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, {11, 11}));
    e.small_silhouette = small.mask;
    e.small_area = static_cast<int>(small.mask.Count());
    e.scale = 0.25;
    e.tau = 15;
    e.distance = cv::Mat(full.mask.size(), CV_32F, cv::Scalar(distance));
    e.small_distance = DistanceAtRenderScale(e.distance, e.scale);
    return e;
  }

  Joints pose_;
  std::optional<Camera> camera_;
  BodyShape shape_;
  JointBounds bounds_;
  std::unique_ptr<Likelihood> lik_;
};

TEST_F(LikelihoodTest, ESilIsZeroForTheSameMaskAndOneForDisjointOnes) {
  const ImageEvidence e = EvidenceOf(pose_);
  EXPECT_NEAR(lik_->Evaluate(pose_, e).e_sil, 0.0, 1e-12);
  Joints away = pose_;
  away.row(0).array() += 3000;  // 3 m to the side: no overlap
  EXPECT_NEAR(lik_->Evaluate(away, e).e_sil, 1.0, 1e-12);
  Joints near = pose_;
  near.row(0).array() += 60;
  const double partial = lik_->Evaluate(near, e).e_sil;
  EXPECT_GT(partial, 0.05);
  EXPECT_LT(partial, 0.95);
}

TEST_F(LikelihoodTest, EEdgeIsTheMeanTruncatedDistanceOnTheOutline) {
  // A distance map of 3 px everywhere: every outline point reads 3.
  ImageEvidence e = EvidenceOf(pose_, 3.0f);
  EXPECT_NEAR(lik_->Evaluate(pose_, e).e_edge, 3.0, 1e-9);
  // 0 px on the left half, tau on the right: the mean is tau times the share of
  // outline points on the right, which the test counts itself.
  const int split =
      static_cast<int>(std::lround(camera_->Project(pose_.col(kPelvis))->x()));
  e.distance.colRange(0, split).setTo(0.0f);
  e.small_distance = DistanceAtRenderScale(e.distance, e.scale);
  auto renderer = SameRenderer();
  RenderedBody small;
  ASSERT_TRUE(
      renderer->Render(pose_, shape_, camera_->Scaled(0.25), &small).ok());
  int right = 0, total = 0;
  for (int y = 0; y < small.outline.size().height; ++y) {
    for (int x = 0; x < small.outline.size().width; ++x) {
      if (!small.outline.at(x, y)) continue;
      ++total;
      right += std::lround((x + 0.5) / 0.25 - 0.5) >= split;
    }
  }
  ASSERT_GT(total, 20);
  EXPECT_NEAR(lik_->Evaluate(pose_, e).e_edge, 3.0 * right / total, 1e-9);
  // The cost combines both terms with the documented weights.
  const LikelihoodTerms t = lik_->Evaluate(pose_, e);
  EXPECT_NEAR(t.cost,
              lik_->options().a * t.e_sil + lik_->options().b * t.e_edge,
              1e-12);
}

TEST_F(LikelihoodTest, CriterionOneRejectsAHandOutsideTheSilhouette) {
  const ImageEvidence e = EvidenceOf(pose_);
  Joints2d px;
  ASSERT_TRUE(lik_->ProjectJoints(pose_, &px));
  EXPECT_TRUE(lik_->LimbsInside(px, e));
  Joints reaching = pose_;
  reaching.col(kRWrist) +=
      Eigen::Vector3d(450, 0, 250);  // the hand far out to the side
  ASSERT_TRUE(lik_->ProjectJoints(reaching, &px));
  EXPECT_FALSE(lik_->LimbsInside(px, e));
  EXPECT_TRUE(
      lik_->HeadAndFootInBounds(px, e));  // criterion II does not look at hands
}

// The overlap barely changes when a pose slides along the camera ray; the
// silhouette's foot point on the floor does.
TEST_F(LikelihoodTest, TheFootPointTellsADepthError) {
  ImageEvidence e = EvidenceOf(pose_);
  ASSERT_TRUE(lik_->SilhouetteFootOnFloor(e).has_value());
  EXPECT_GT(lik_->FootPointAgreement(pose_, e), 0.95);
  Eigen::Vector3d ray = pose_.col(kPelvis) - camera_->centre();
  ray.z() = 0;
  ray.normalize();
  Joints farther = pose_;
  farther.colwise() += 1000 * ray;  // a metre further along the ray
  EXPECT_LT(lik_->FootPointAgreement(farther, e), 0.1);
  Joints nearer = pose_;
  nearer.colwise() -= 600 * ray;
  EXPECT_LT(lik_->FootPointAgreement(nearer, e), 0.5);
  // Feet cut off by the frame's bottom edge: no foot point, no verdict.
  e.bounds.height = camera_->height() - e.bounds.y;
  EXPECT_FALSE(lik_->SilhouetteFootOnFloor(e).has_value());
  EXPECT_EQ(lik_->FootPointAgreement(farther, e), 1.0);
}

// A stride along the camera ray: the near foot, lifting off, is lower in the
// picture than the planted far one, so it makes the box's bottom; judging the
// depth by the foot lowest in the world would call a true pose 500 mm off.
TEST_F(LikelihoodTest, TheFootPointIsTheFootLowestInThePicture) {
  Eigen::Vector3d ray = pose_.col(kPelvis) - camera_->centre();
  ray.z() = 0;
  ray.normalize();
  Joints stride = pose_;
  const double ground = std::min(pose_(2, kLAnkle), pose_(2, kRAnkle));
  stride.col(kRAnkle) -= 500 * ray;  // near, 30 mm up
  stride(2, kRAnkle) = ground + 30;
  stride.col(kRKnee) -= 250 * ray;
  stride.col(kLAnkle) += 500 * ray;  // far, planted
  stride(2, kLAnkle) = ground;
  stride.col(kLKnee) += 250 * ray;
  ASSERT_GT(camera_->Project(stride.col(kRAnkle))->y(),
            camera_->Project(stride.col(kLAnkle))->y() + 10);
  const ImageEvidence e = EvidenceOf(stride);
  ASSERT_TRUE(lik_->SilhouetteFootOnFloor(e).has_value());
  EXPECT_GT(lik_->FootPointAgreement(stride, e), 0.9);
  // A metre further along the ray is still a depth error.
  Joints farther = stride;
  farther.colwise() += 1000 * ray;
  EXPECT_LT(lik_->FootPointAgreement(farther, e), 0.1);
}

TEST_F(LikelihoodTest, CriterionTwoRejectsAPoseShrunkInsideTheSilhouette) {
  const ImageEvidence e = EvidenceOf(pose_);
  Joints2d px;
  ASSERT_TRUE(lik_->ProjectJoints(pose_, &px));
  EXPECT_TRUE(lik_->HeadAndFootInBounds(px, e));
  // Scaled to 75 % about the pelvis: every limb stays inside, the head and feet
  // do not reach the box.
  Joints shrunk = pose_;
  for (int j = 0; j < kNumJoints; ++j)
    shrunk.col(j) =
        pose_.col(kPelvis) + 0.75 * (pose_.col(j) - pose_.col(kPelvis));
  ASSERT_TRUE(lik_->ProjectJoints(shrunk, &px));
  EXPECT_TRUE(lik_->LimbsInside(px, e));
  EXPECT_FALSE(lik_->HeadAndFootInBounds(px, e));
  double head, foot;
  Likelihood::NormalisedHeadFoot(px, e.bounds, &head, &foot);
  EXPECT_GT(head, bounds_.head_max);
  EXPECT_LT(foot, bounds_.foot_min);
}

// The filter's staged criteria give the same answer as projecting every joint
// and then testing the enabled criteria, for poses that pass and fail each.
TEST_F(LikelihoodTest, StagedCriteriaEqualTheCriteriaOneByOne) {
  const ImageEvidence e = EvidenceOf(pose_);
  std::mt19937 rng(5);
  std::normal_distribution<double> mm(0, 120);
  int passed = 0, failed = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Joints pose = pose_;
    for (int j = 0; j < kNumJoints; ++j)
      pose.col(j) += Eigen::Vector3d(mm(rng), mm(rng), mm(rng));
    if (trial % 50 == 0) pose.row(1).array() -= 20000;  // behind the camera
    Joints2d px;
    const bool projected = lik_->ProjectJoints(pose, &px);
    for (const bool limbs : {false, true}) {
      for (const bool head_foot : {false, true}) {
        const bool expected =
            projected && (!head_foot || lik_->HeadAndFootInBounds(px, e)) &&
            (!limbs || lik_->LimbsInside(px, e));
        EXPECT_EQ(lik_->PassesCriteria(pose, e, limbs, head_foot), expected)
            << "trial " << trial;
        (expected ? passed : failed)++;
      }
    }
  }
  EXPECT_GT(passed, 100);
  EXPECT_GT(failed, 100);
}

TEST_F(LikelihoodTest, RefusesBadOptions) {
  Likelihood::Options o;
  o.a = -1;
  EXPECT_FALSE(Likelihood::Create(o, *camera_, shape_, bounds_, 0.25).ok());
  o = {};
  o.alpha = 2;
  EXPECT_FALSE(Likelihood::Create(o, *camera_, shape_, bounds_, 0.25).ok());
  EXPECT_FALSE(Likelihood::Create({}, *camera_, shape_, bounds_, 0).ok());
}

}  // namespace
}  // namespace posestream::core
