#include "core/evidence/part_outline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/evidence/renderer.h"
#include "core/synth/synth_motion.h"
#include "tests/test_cameras.h"

namespace posestream::core {
namespace {

// The tangents at the solid's own size.
std::unique_ptr<BodyRenderer> Renderer(BodyRenderer::Outline outline,
                                       int ring_points = 8) {
  BodyRenderer::Options options;
  options.outline = outline;
  options.ring_points = ring_points;
  options.tangent_widen = 1;
  return *BodyRenderer::Create(options);
}

// Pixels set in both masks over pixels set in either.
double Overlap(const BitMask& a, const BitMask& b) {
  int64_t both = 0, either = 0;
  for (int y = 0; y < a.size().height; ++y) {
    for (int w = 0; w < a.words_per_row(); ++w) {
      both += std::popcount(a.row(y)[w] & b.row(y)[w]);
      either += std::popcount(a.row(y)[w] | b.row(y)[w]);
    }
  }
  return either == 0 ? 1.0 : static_cast<double>(both) / either;
}

TEST(PartOutlineTest, CylinderMatchesItsAnalyticAreaAndBox) {
  Calibration cal;
  cal.fx = cal.fy = 800;
  cal.cx = 320.37;  // off the pixel grid
  cal.cy = 240.21;
  const Camera camera = *Camera::Create(cal);
  const double f = 800, r = 100, half = 500, depth = 5000;
  const PlacedPart cylinder =
      MakeRoundPart({0, -half, depth}, {0, half, depth}, r, r);
  RenderedBody out;
  ASSERT_TRUE(Renderer(BodyRenderer::Outline::kTangents)
                  ->RenderParts({&cylinder, 1}, camera, &out)
                  .ok());
  // The sides are the tangents (2 f r / d apart); the caps are the end
  // circles' projections, half-ellipses f half / (d - r) - f half / d deep
  // beyond the axis' ends.
  const double width = 2 * f * r / depth;
  const double cap_depth = f * half / (depth - r) - f * half / depth;
  EXPECT_NEAR(out.bounds.width, width, 1.5);
  EXPECT_NEAR(out.bounds.height, 2 * f * half / (depth - r), 1.5);
  const double area = width * (2 * f * half / depth) +
                      std::numbers::pi * (f * r / depth) * cap_depth;
  EXPECT_NEAR(out.mask.Count(), area, 0.015 * area);
}

TEST(PartOutlineTest, ATaperedPartSeenEndOnIsItsWiderEnd) {
  // Along the line of sight the outline falls back to the outer ellipse.
  const Camera camera = FrontCamera({0, 0, 0}, 3000);
  const PlacedPart cone = MakeRoundPart({0, -200, 0}, {0, 200, 0}, 150, 60);
  cv::Point2f vertices[PartOutline::kMaxVertices];
  const int n = PartOutline::Trace(cone, camera, 1, vertices);
  ASSERT_EQ(n, PartOutline::kMaxVertices);
  // The near end (radius 150 mm at 2800 mm) is the outer one.
  const double radius_px = 760 * 150 / 2800.0;
  for (int i = 0; i < n; ++i) {
    const double off = std::hypot(vertices[i].x - 320, vertices[i].y - 240);
    EXPECT_NEAR(off, radius_px, 0.05 * radius_px) << i;
  }
}

TEST(PartOutlineTest, ABehindTheCameraPartIsNotTraced) {
  const Camera camera = FrontCamera({0, 0, 0}, 3000);
  const PlacedPart behind = MakeRoundPart({0, -3100, 0}, {0, -2000, 0}, 50, 50);
  cv::Point2f vertices[PartOutline::kMaxVertices];
  EXPECT_EQ(PartOutline::Trace(behind, camera, 1, vertices), 0);
}

TEST(PartOutlineTest, BodyMatchesFineRingsFromEverySide) {
  // The whole body, turned to 12 headings in front of a camera with the lens
  // distortion of a real one: the tangents against the hull of 64-point
  // rings (a close approximation of the true silhouette).
  WalkOptions walk;
  walk.frames = 40;
  const std::vector<WalkFrame> frames = *GenerateWalk(walk, SynthBody{});
  const BodyShape shape = BodyShape::ForHeight(1750);
  const auto fine = Renderer(BodyRenderer::Outline::kRings, 64);
  const auto tangents = Renderer(BodyRenderer::Outline::kTangents);
  const auto rings = Renderer(BodyRenderer::Outline::kRings, 8);
  double worst = 1, rings_worst = 1;
  for (int heading = 0; heading < 12; ++heading) {
    const double t = 2 * std::numbers::pi * heading / 12;
    const Joints& j = frames[(heading * 7) % frames.size()].joints;
    const Eigen::Vector3d pelvis = j.col(kPelvis);
    Eigen::Matrix3d turn;
    turn << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
    const Joints turned = (turn * (j.colwise() - pelvis)).colwise() + pelvis;
    Camera camera = FrontCamera(pelvis, 3500, 760, 320.3, 240.4);
    Calibration cal = camera.calibration();
    cal.distortion = {-0.2, 0.1, 0.001, -0.001, 0};
    camera = *Camera::Create(cal);
    RenderedBody a, b, c;
    ASSERT_TRUE(fine->Render(turned, shape, camera, &a).ok());
    ASSERT_TRUE(tangents->Render(turned, shape, camera, &b).ok());
    ASSERT_TRUE(rings->Render(turned, shape, camera, &c).ok());
    worst = std::min(worst, Overlap(a.mask, b.mask));
    rings_worst = std::min(rings_worst, Overlap(a.mask, c.mask));
    // Measured: 0.4-0.7 % smaller (the caps are sampled); the 8-point
    // rings are 0.6-1.9 % larger.
    EXPECT_NEAR(b.mask.Count(), a.mask.Count(), 0.01 * a.mask.Count())
        << "heading " << heading;
  }
  // Measured: 0.990 against the 8-point rings' 0.979.
  EXPECT_GT(worst, 0.98) << "rings' worst " << rings_worst;
  // At least as close as the 8-point rings the likelihood used before.
  EXPECT_GE(worst, rings_worst - 0.005);
}

TEST(PartOutlineTest, WidenScalesTheSectionsAndIsBounded) {
  const Camera camera = FrontCamera({0, 0, 0}, 3000);
  const PlacedPart limb = MakeRoundPart({0, 0, -300}, {0, 0, 300}, 60, 60);
  cv::Point2f own[PartOutline::kMaxVertices], wide[PartOutline::kMaxVertices];
  ASSERT_EQ(PartOutline::Trace(limb, camera, 1, own),
            PartOutline::kMaxVertices);
  ASSERT_EQ(PartOutline::Trace(limb, camera, 1.05, wide),
            PartOutline::kMaxVertices);
  // A vertical limb at the image centre: its width across is 1.05 times.
  const auto width = [](const cv::Point2f* v) {
    float lo = v[0].x, hi = v[0].x;
    for (int i = 1; i < PartOutline::kMaxVertices; ++i) {
      lo = std::min(lo, v[i].x);
      hi = std::max(hi, v[i].x);
    }
    return hi - lo;
  };
  EXPECT_NEAR(width(wide) / width(own), 1.05, 0.002);
  BodyRenderer::Options options;
  options.tangent_widen = 0.1;
  EXPECT_FALSE(BodyRenderer::Create(options).ok());
}

}  // namespace
}  // namespace posestream::core
