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
  for (int k = 0; k < 3; ++k) {
    const FrameResult r = track(d.jpeg[k]);
    ASSERT_EQ(r.quality.state, TrackState::kTracking) << k;
    // The first frame starts from the truth with every particle.
    if (k > 0) {
      EXPECT_EQ(r.estimate.particles_used, 20) << k;
    }
  }
  bool lost = false;
  for (int k = 0; k < 8 && !lost; ++k)
    lost = track(d.empty_scene_jpeg[k]).quality.state == TrackState::kLost;
  ASSERT_TRUE(lost) << "the empty scene never lost the track";
  // The cap follows the state before each frame, and the filter's count
  // follows its cap one step later (as with the latency budget's), so the
  // second frame after the loss searches with every particle, and so do the
  // frames until the track is trusted again.
  const FrameResult back = track(d.jpeg[3]);
  EXPECT_NE(back.quality.state, TrackState::kTracking);
  EXPECT_EQ(track(d.jpeg[4]).estimate.particles_used, 60);

  // A cap set from outside (the server's latency budget) still bounds both.
  session->SetParticleCap(40);
  track(d.jpeg[5]);
  EXPECT_LE(track(d.jpeg[6]).estimate.particles_used, 40);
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

}  // namespace
}  // namespace posestream::core
