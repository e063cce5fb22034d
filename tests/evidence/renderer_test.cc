#include "core/evidence/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/synth/synth_motion.h"
#include "tests/test_cameras.h"

namespace posestream::core {
namespace {

// A distortion-free camera at the world origin looking along +z (world = camera
// frame).
Camera PinholeCamera() {
  Calibration cal;
  cal.fx = cal.fy = 800;
  // Off the pixel grid, so that edges do not fall exactly on pixel centres.
  cal.cx = 320.37;
  cal.cy = 240.21;
  return *Camera::Create(cal);
}

std::unique_ptr<BodyRenderer> MakeRenderer() {
  BodyRenderer::Options options;
  options.ring_points = 32;
  return *BodyRenderer::Create(options);
}

TEST(RendererTest, CylinderMaskMatchesAnalyticAreaAndBox) {
  const Camera camera = PinholeCamera();
  const double f = 800, r = 100, half = 500, depth = 5000;
  const PlacedPart cylinder =
      MakeRoundPart({0, -half, depth}, {0, half, depth}, r, r);
  RenderedBody out;
  ASSERT_TRUE(MakeRenderer()->RenderParts({&cylinder, 1}, camera, &out).ok());
  // Silhouette width of a cylinder at distance d: 2 f r / sqrt(d^2 - r^2); its
  // length reaches f * half / (d - r) at the near rim of each end.
  const double width = 2 * f * r / std::sqrt(depth * depth - r * r);
  const double height = 2 * f * half / (depth - r);
  EXPECT_NEAR(out.bounds.width, width, 1.5);
  EXPECT_NEAR(out.bounds.height, height, 1.5);
  EXPECT_NEAR(out.bounds.x + out.bounds.width / 2.0, 320.37 + 0.5, 1.0);
  EXPECT_NEAR(out.bounds.y + out.bounds.height / 2.0, 240.21 + 0.5, 1.0);
  // Area: the side (2 f r / d by 2 f half / d) plus two half-ellipse end caps.
  const double side = (2 * f * r / depth) * (2 * f * half / depth);
  const double cap_depth = f * half / (depth - r) - f * half / depth;
  const double area = side + std::numbers::pi * (f * r / depth) * cap_depth;
  EXPECT_NEAR(out.mask.Count(), area, 0.015 * area);
}

TEST(RendererTest, FewRingPointsKeepTheMeanWidth) {
  // A cylinder turned about its own axis: the polygon's width changes with
  // the angle, but its mean must be the circle's diameter.
  const Camera camera = PinholeCamera();
  const double f = 800, r = 300, depth = 3000;
  BodyRenderer::Options options;
  options.ring_points = 8;
  const auto renderer = *BodyRenderer::Create(options);
  PlacedPart cylinder = MakeRoundPart({0, -500, depth}, {0, 500, depth}, r, r);
  constexpr int kAngles = 64;
  double mean_width = 0;
  for (int k = 0; k < kAngles; ++k) {
    const double a = std::numbers::pi / 4 * k / kAngles;  // the 8-gon's period
    cylinder.width_axis = Eigen::Vector3d(std::cos(a), 0, std::sin(a));
    cylinder.depth_axis = Eigen::Vector3d(-std::sin(a), 0, std::cos(a));
    RenderedBody out;
    ASSERT_TRUE(renderer->RenderParts({&cylinder, 1}, camera, &out).ok());
    mean_width += cv::countNonZero(out.mask.ToMat().row(240)) /
                  static_cast<double>(kAngles);
  }
  // The silhouette of a circle of radius r at distance d is 2 f r /
  // sqrt(d^2 - r^2) wide; an inscribed 8-gon would be 2.5 % narrower.
  const double width = 2 * f * r / std::sqrt(depth * depth - r * r);
  EXPECT_NEAR(mean_width, width, 0.006 * width);
}

TEST(RendererTest, ConeIsNarrowerAtItsThinEnd) {
  const Camera camera = PinholeCamera();
  const PlacedPart cone =
      MakeRoundPart({0, -400, 4000}, {0, 400, 4000}, 120, 40);
  RenderedBody out;
  ASSERT_TRUE(MakeRenderer()->RenderParts({&cone, 1}, camera, &out).ok());
  const int top = out.bounds.y + 3,
            bottom = out.bounds.y + out.bounds.height - 4;
  const cv::Mat mask = out.mask.ToMat();
  const int wide = cv::countNonZero(mask.row(top)),
            narrow = cv::countNonZero(mask.row(bottom));
  EXPECT_NEAR(wide, 2 * 800 * 120 / 4000.0, 2.5);
  EXPECT_NEAR(narrow, 2 * 800 * 40 / 4000.0, 2.5);
}

TEST(RendererTest, OutlineIsTheMaskBoundary) {
  const Camera camera = PinholeCamera();
  const PlacedPart cylinder =
      MakeRoundPart({0, -500, 5000}, {0, 500, 5000}, 100, 100);
  RenderedBody out;
  ASSERT_TRUE(MakeRenderer()->RenderParts({&cylinder, 1}, camera, &out).ok());
  cv::Mat outside_mask;
  cv::bitwise_and(out.outline.ToMat(), ~out.mask.ToMat(), outside_mask);
  EXPECT_EQ(cv::countNonZero(outside_mask), 0);
  // About the perimeter of a 32 x 163 px shape.
  EXPECT_NEAR(out.outline.Count(), 2 * (32 + 163), 30);
}

TEST(RendererTest, BodyCoversItsJointsAndScales) {
  WalkOptions walk;
  walk.frames = 1;
  const Joints joints = (*GenerateWalk(walk, SynthBody{}))[0].joints;
  // Look at the body from 4 m away along world -y.
  const Camera camera = FrontCamera(joints.col(kPelvis), 4000);
  const auto renderer = MakeRenderer();
  const BodyShape shape = BodyShape::ForHeight(1750);
  RenderedBody full, quarter;
  ASSERT_TRUE(renderer->Render(joints, shape, camera, &full).ok());
  ASSERT_TRUE(
      renderer->Render(joints, shape, camera.Scaled(0.25), &quarter).ok());
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d px = *camera.Project(joints.col(j));
    EXPECT_TRUE(full.mask.at(static_cast<int>(std::lround(px.x())),
                             static_cast<int>(std::lround(px.y()))))
        << kJointNames[j];
  }
  // About 1.75 m tall at 4 m: f * 1750 / 4000 px.
  EXPECT_NEAR(full.bounds.height, 760 * 1750 / 4000.0, 25);
  const double ratio =
      quarter.mask.Count() / static_cast<double>(full.mask.Count());
  EXPECT_NEAR(ratio, 1.0 / 16, 0.01);
  EXPECT_EQ(quarter.mask.size().width, 160);
}

TEST(RendererTest, RefusesBadOptions) {
  BodyRenderer::Options options;
  options.ring_points = 2;
  EXPECT_FALSE(BodyRenderer::Create(options).ok());
}

TEST(RendererTest, ShapeForHeightScalesAndValidates) {
  const BodyShape tall = BodyShape::ForHeight(1900),
                  small = BodyShape::ForHeight(1500);
  EXPECT_TRUE(tall.Validate().ok());
  EXPECT_GT(tall.parts[kTorso].proximal_width,
            small.parts[kTorso].proximal_width);
  BodyShape bad = tall;
  bad.parts[kHeadPart].distal_width = -1;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace posestream::core
