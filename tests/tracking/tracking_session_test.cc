#include "core/tracking/tracking_session.h"

#include <gtest/gtest.h>

#include "core/tracking/track_quality.h"
#include "tests/tracking/session_test_data.h"

namespace posestream::core {
namespace {

// With particles_while_tracking, a sure track runs that many particles and a
// track in doubt all of them: the empty scene loses the person, and the
// frames that follow search with the whole set until the track is trusted.
TEST(TrackingSessionTest, ParticlesWhileTrackingWidenTheSearchOnlyInDoubt) {
  const Fixture& d = Data();
  SessionConfig c = d.config;
  c.filter.num_particles = 60;
  c.particles_while_tracking = 20;
  auto session = *TrackingSession::Create(c, d.background);
  int frame = 0;
  const auto track = [&](const std::string& jpeg) {
    absl::StatusOr<FrameResult> r = session->ProcessJpeg(frame++, jpeg);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? *r : FrameResult();
  };
  // The cap follows the recovery monitor, not the answers' quicker verdict.
  const auto recovery = [&] { return session->recovery_state().state; };
  for (int k = 0; k < 3; ++k) {
    const FrameResult r = track(d.jpeg[k]);
    ASSERT_EQ(recovery(), TrackState::kTracking) << k;
    // The first frame starts from the truth with every particle.
    if (k > 0) {
      EXPECT_EQ(r.estimate.particles_used, 20) << k;
    }
  }
  bool lost = false;
  for (int k = 0; k < 8 && !lost; ++k) {
    track(d.empty_scene_jpeg[k]);
    lost = recovery() == TrackState::kLost;
  }
  ASSERT_TRUE(lost) << "the empty scene never lost the track";
  // The cap follows the state before each frame, and the filter's count
  // follows its cap one step later (as with the latency budget's), so the
  // second frame after the loss searches with every particle, and so do the
  // frames until the track is trusted again.
  track(d.jpeg[3]);
  EXPECT_NE(recovery(), TrackState::kTracking);
  EXPECT_EQ(track(d.jpeg[4]).estimate.particles_used, 60);

  // A cap set from outside (the server's latency budget) still bounds both.
  session->SetParticleCap(40);
  track(d.jpeg[5]);
  EXPECT_LE(track(d.jpeg[6]).estimate.particles_used, 40);
}

// The answers' verdict loses the track at the first empty frame; the filter
// re-seeds only once its slower recovery monitor is LOST, and the verdict
// trusts the person again sooner than the recovery monitor does.
TEST(TrackingSessionTest, TheVerdictIsQuickerThanTheRecovery) {
  const Fixture& d = Data();
  auto session = *TrackingSession::Create(d.config, d.background);
  int frame = 0;
  const auto track = [&](const std::string& jpeg) {
    absl::StatusOr<FrameResult> r = session->ProcessJpeg(frame++, jpeg);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? *r : FrameResult();
  };
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(track(d.jpeg[k]).quality.state, TrackState::kTracking) << k;
  EXPECT_EQ(track(d.empty_scene_jpeg[0]).quality.state, TrackState::kLost);
  EXPECT_EQ(session->recovery_state().state, TrackState::kTracking);
  const int to_lose = d.config.recovery_monitor.frames_to_lose;
  for (int k = 1; k < to_lose; ++k) {
    const FrameResult r = track(d.empty_scene_jpeg[k]);
    EXPECT_EQ(r.quality.state, TrackState::kLost) << k;
    EXPECT_EQ(r.estimate.particles_reseeded, 0) << k;
  }
  EXPECT_EQ(session->recovery_state().state, TrackState::kLost);
  // The person is back: the recovery monitor needs frames_to_trust good
  // frames in a row, the verdict fewer.
  int verdict_back = -1, recovery_back = -1;
  for (int k = 0; k < 20 && recovery_back < 0; ++k) {
    const FrameResult r = track(d.jpeg[3 + k]);
    if (verdict_back < 0 && r.quality.state == TrackState::kTracking)
      verdict_back = k;
    if (session->recovery_state().state == TrackState::kTracking)
      recovery_back = k;
  }
  ASSERT_GE(recovery_back, 0) << "the recovery monitor never trusted again";
  EXPECT_GE(verdict_back, 0);
  EXPECT_LT(verdict_back, recovery_back);
}

TEST(TrackingSessionTest, ParticlesWhileTrackingBeyondTheCountIsRefused) {
  SessionConfig c = Data().config;
  c.particles_while_tracking = c.filter.num_particles + 1;
  const auto session = TrackingSession::Create(c, Data().background);
  ASSERT_FALSE(session.ok());
  EXPECT_NE(session.status().message().find("particles_while_tracking"),
            std::string::npos);
  c.particles_while_tracking = -1;
  EXPECT_FALSE(TrackingSession::Create(c, Data().background).ok());
}

// A frame index far ahead of the last one is predicted max_prediction_steps
// steps, not the whole gap: the same estimate as a gap of exactly that many,
// a different one from a gap of one step more.
TEST(TrackingSessionTest, AGapIsPredictedAtMostMaxPredictionSteps) {
  const Fixture& d = Data();
  const auto third_estimate = [&](int cap, int64_t third_index) {
    SessionConfig c = d.config;
    c.max_prediction_steps = cap;
    auto session = *TrackingSession::Create(c, d.background);
    const int64_t index[] = {0, 1, third_index};
    FrameResult r;
    for (int k = 0; k < 3; ++k) {
      absl::StatusOr<FrameResult> t = session->ProcessJpeg(index[k], d.jpeg[k]);
      EXPECT_TRUE(t.ok()) << t.status();
      if (t.ok()) r = *t;
    }
    return r.estimate.joints;
  };
  const Joints two_steps = third_estimate(2, 3);
  EXPECT_EQ(third_estimate(2, 1000000001), two_steps);
  EXPECT_NE(third_estimate(3, 1000000001), two_steps);
}

TEST(TrackingSessionTest, MaxPredictionStepsOutOfRangeIsRefused) {
  SessionConfig c = Data().config;
  for (const int bad : {0, -1, 100001}) {
    c.max_prediction_steps = bad;
    const auto session = TrackingSession::Create(c, Data().background);
    ASSERT_FALSE(session.ok()) << bad;
    EXPECT_NE(session.status().message().find("max_prediction_steps"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace posestream::core
