#include "core/tracking/silhouette_travel.h"

#include <gtest/gtest.h>

#include <cmath>

namespace posestream::core {
namespace {

// A walker 20 mm a frame along +y, with the foot point's lateral jitter.
Eigen::Vector2d Walk(int frame) {
  return {500 + 15.0 * std::sin(1.3 * frame), 20.0 * frame};
}

TEST(SilhouetteTravelTest, TheFitFollowsTheWalkOnceTheWindowHoldsEnough) {
  SilhouetteTravel travel;  // 20 frames, 8 points
  for (int f = 1; f <= 7; ++f) {
    travel.Observe(1, Walk(f));
    EXPECT_FALSE(travel.Velocity()) << f;
  }
  for (int f = 8; f <= 40; ++f) travel.Observe(1, Walk(f));
  ASSERT_TRUE(travel.Velocity());
  EXPECT_NEAR(travel.Velocity()->y(), 20, 0.5);
  EXPECT_NEAR(travel.Velocity()->x(), 0, 2);
  EXPECT_EQ(travel.state().points.size(), 20u);
  EXPECT_EQ(travel.state().clock, 40);
}

TEST(SilhouetteTravelTest, ACutForgetsTheWalkBeforeIt) {
  SilhouetteTravel travel;
  for (int f = 1; f <= 30; ++f) travel.Observe(1, Walk(f));
  ASSERT_TRUE(travel.Velocity());
  // 1 m sideways between two frames: a cut. Only the points after it count.
  travel.Observe(1, Walk(31) + Eigen::Vector2d(1000, 0));
  EXPECT_EQ(travel.state().points.size(), 1u);
  EXPECT_FALSE(travel.Velocity());
  // A gap of frames allows as much per frame: 5 frames, 100 mm is a walk.
  SilhouetteTravel gapped;
  for (int f = 1; f <= 10; ++f) gapped.Observe(1, Walk(f));
  gapped.Observe(5, Walk(15));
  EXPECT_EQ(gapped.state().points.size(), 11u);
}

TEST(SilhouetteTravelTest, FramesWithoutAFootAgeTheWindow) {
  SilhouetteTravel travel;
  for (int f = 1; f <= 20; ++f) travel.Observe(1, Walk(f));
  ASSERT_TRUE(travel.Velocity());
  for (int f = 21; f <= 32; ++f) travel.Observe(1, std::nullopt);
  EXPECT_EQ(travel.state().points.size(), 8u);  // frames 13..20 remain
  EXPECT_TRUE(travel.Velocity());
  travel.Observe(1, std::nullopt);
  EXPECT_FALSE(travel.Velocity());
}

TEST(SilhouetteTravelTest, StandingStillGivesNoDirection) {
  SilhouetteTravel travel;
  for (int f = 1; f <= 30; ++f)
    travel.Observe(1, Eigen::Vector2d(500 + 15.0 * std::sin(1.3 * f), 0));
  EXPECT_FALSE(travel.Velocity());
}

TEST(SilhouetteTravelTest, OffKeepsNothing) {
  SilhouetteTravel::Options o;
  o.window_frames = 0;
  SilhouetteTravel travel(o);
  for (int f = 1; f <= 30; ++f) travel.Observe(1, Walk(f));
  EXPECT_TRUE(travel.state().points.empty());
  EXPECT_FALSE(travel.Velocity());
}

// A restored state continues as the original; points a snapshot should not
// hold (outside the window, out of order, not finite) are dropped.
TEST(SilhouetteTravelTest, RestoreContinuesAndDropsWhatDoesNotFit) {
  SilhouetteTravel a;
  for (int f = 1; f <= 25; ++f) a.Observe(1, Walk(f));
  SilhouetteTravel b;
  b.Restore(a.state());
  a.Observe(1, Walk(26));
  b.Observe(1, Walk(26));
  ASSERT_TRUE(a.Velocity() && b.Velocity());
  EXPECT_EQ(*a.Velocity(), *b.Velocity());

  SilhouetteTravel::State hostile;
  hostile.clock = 100;
  hostile.points = {{50, {0, 0}},                        // outside the window
                    {90, {0, 10}},
                    {85, {0, 20}},                       // out of order
                    {95, {NAN, 0}},                      // not finite
                    {100, {0, 30}},
                    {200, {0, 40}}};                     // after the clock
  SilhouetteTravel c;
  c.Restore(hostile);
  ASSERT_EQ(c.state().points.size(), 2u);
  EXPECT_EQ(c.state().points[0].frame, 90);
  EXPECT_EQ(c.state().points[1].frame, 100);

  hostile.clock = INT64_MAX;  // Observe must not overflow it
  c.Restore(hostile);
  c.Observe(1, Walk(1));
  EXPECT_LT(c.state().clock, INT64_MAX / 2);
}

}  // namespace
}  // namespace posestream::core
