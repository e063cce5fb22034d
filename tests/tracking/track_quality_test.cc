#include "core/tracking/track_quality.h"

#include <gtest/gtest.h>

namespace posestream::core {
namespace {

// One frame of the given overlap (both ways), a box that agrees, no fallback.
TrackQuality Frame(TrackMonitor* m, double overlap) {
  return m->Update(true, overlap, overlap, 1.0, false);
}

TEST(TrackQualityTest, ConfidenceComesFromTheImage) {
  TrackMonitor m({});
  EXPECT_NEAR(m.Update(true, 0.81, 1.0, 1.0, false).confidence, 0.9, 1e-12);
  EXPECT_NEAR(m.Update(true, 0.81, 1.0, 0.5, false).confidence, 0.45, 1e-12);
  EXPECT_NEAR(m.Update(true, 0.81, 1.0, 1.0, true).confidence, 0.45, 1e-12);
  EXPECT_NEAR(m.Update(true, 0.81, 1.0, 1.0, false, 0.5).confidence, 0.45,
              1e-12);
  EXPECT_EQ(m.Update(false, 1.0, 1.0, 1.0, false).confidence, 0.0);
}

TEST(TrackQualityTest, LosesAfterABadStreakAndTrustsAfterAGoodOne) {
  TrackMonitor::Options o;
  o.frames_to_lose = 3;
  o.frames_to_trust = 4;
  TrackMonitor m(o);
  EXPECT_EQ(Frame(&m, 0.9).state, TrackState::kTracking);
  // Two bad frames are noise; the third in a row is a loss.
  EXPECT_EQ(Frame(&m, 0.1).state, TrackState::kTracking);
  EXPECT_EQ(Frame(&m, 0.1).state, TrackState::kTracking);
  EXPECT_EQ(Frame(&m, 0.9).state, TrackState::kTracking);
  EXPECT_EQ(Frame(&m, 0.1).state, TrackState::kTracking);
  EXPECT_EQ(Frame(&m, 0.1).state, TrackState::kTracking);
  EXPECT_EQ(Frame(&m, 0.1).state, TrackState::kLost);
  EXPECT_EQ(Frame(&m, 0.5).state, TrackState::kLost);  // neither good nor bad
  EXPECT_EQ(Frame(&m, 0.9).state, TrackState::kReacquiring);
  // A bad frame while reacquiring is a loss again at once.
  EXPECT_EQ(Frame(&m, 0.1).state, TrackState::kLost);
  EXPECT_EQ(Frame(&m, 0.9).state, TrackState::kReacquiring);
  EXPECT_EQ(Frame(&m, 0.9).state, TrackState::kReacquiring);
  EXPECT_EQ(Frame(&m, 0.9).state, TrackState::kReacquiring);
  const TrackQuality back = Frame(&m, 0.9);
  EXPECT_EQ(back.state, TrackState::kTracking);
  EXPECT_TRUE(back.reacquired);
  EXPECT_EQ(m.state().reacquisitions, 1);
  EXPECT_EQ(m.state().frames_lost, 3);
}

TEST(TrackQualityTest, RestoredMonitorContinuesTheSame) {
  TrackMonitor::Options o;
  o.frames_to_lose = 2;
  TrackMonitor a(o);
  Frame(&a, 0.1);
  TrackMonitor b(o);
  b.Restore(a.state());
  EXPECT_EQ(Frame(&a, 0.1).state, TrackState::kLost);
  EXPECT_EQ(Frame(&b, 0.1).state, TrackState::kLost);
}

TEST(TrackQualityTest, OptionsAreValidated) {
  TrackMonitor::Options o;
  EXPECT_TRUE(o.Validate().ok());
  o.lost_below = 0.7;  // above good_above
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.frames_to_lose = 0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace posestream::core
