// Sessions carried across a server restart by snapshots (--snapshot_dir):
// the continued session answers exactly as an uninterrupted one, and damaged
// snapshots are refused without stopping the server.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "core/support/text_file.h"
#include "core/tracking/tracking_session.h"
#include "server/session_snapshot.h"
#include "server/tracker_server.h"
#include "tests/server/service_test_data.h"

namespace posestream::server {
namespace {

namespace fs = std::filesystem;

class SnapshotTest : public LocalServiceTest {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("posestream_snapshots_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override {
    server_.reset();
    fs::remove_all(dir_);
  }

  void Start(int every_frames = 0, bool restore_on_start = true) {
    TrackerServer::Options o;
    o.sessions.snapshot_dir = dir_.string();
    o.sessions.snapshot_every_frames = every_frames;
    o.sessions.restore_on_start = restore_on_start;
    StartLocalService(o);
  }
  void Create(const std::string& id) {
    grpc::ClientContext ctx;
    v1::Session s;
    const grpc::Status st = stub_->CreateSession(&ctx, Request(id), &s);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  grpc::StatusCode Get(const std::string& id, v1::Session* s) {
    grpc::ClientContext ctx;
    v1::GetSessionRequest r;
    r.set_session_id(id);
    return stub_->GetSession(&ctx, r, s).error_code();
  }
  std::vector<v1::PoseEstimate> Stream(const std::string& id, int from,
                                       int to) {
    return StreamFrames(*stub_, id, from, to);
  }
  static std::vector<core::FrameResult> Uninterrupted(int to) {
    return UninterruptedResults(to);
  }
  fs::path dir_;
};

TEST_F(SnapshotTest, ARestartedServerContinuesTheSessionExactly) {
  const std::vector<core::FrameResult> expected = Uninterrupted(60);
  Start();
  Create("persist");
  const std::vector<v1::PoseEstimate> before = Stream("persist", 0, 30);
  ASSERT_EQ(before.size(), 30u);
  for (int f = 0; f < 30; ++f) ExpectSame(before[f], expected[f]);
  server_->Shutdown(std::chrono::milliseconds(2000));  // SIGTERM's path
  EXPECT_TRUE(fs::exists(dir_ / "persist.snapshot"));
  server_.reset();

  Start();
  ASSERT_EQ(server_->sessions().FlushSnapshots(TestDeadline(10)), 0);
  EXPECT_FALSE(fs::exists(dir_ / "persist.snapshot"));  // taken in
  v1::Session s;
  ASSERT_EQ(Get("persist", &s), grpc::StatusCode::OK);
  EXPECT_EQ(s.frames_processed(), 30);
  EXPECT_EQ(s.last_frame_index(), 29);
  // The client resends its last frame (the answer may have been lost), then
  // goes on: every answer equals the uninterrupted run's.
  const std::vector<v1::PoseEstimate> after = Stream("persist", 29, 60);
  ASSERT_EQ(after.size(), 31u);
  for (int f = 29; f < 60; ++f) ExpectSame(after[f - 29], expected[f]);
}

// A drain answers a lagged session's held frames before the snapshot is
// written, so the restarted server has every answer: the resent last frame
// gets its kept answer and the session goes on, smoothing afresh.
TEST_F(SnapshotTest, ADrainAnswersALaggedSessionsHeldFramesFirst) {
  constexpr int kLag = 3;
  Start();
  {
    v1::CreateSessionRequest r = Request("lagged");
    r.mutable_tracker()->set_smoothing_lag(kLag);
    grpc::ClientContext ctx;
    v1::Session out;
    ASSERT_TRUE(stub_->CreateSession(&ctx, r, &out).ok());
  }
  // Frames [from, to) written while the answers are read; the stream
  // half-closes only when `half_close`.
  const auto stream = [&](int from, int to, bool half_close,
                          std::vector<v1::PoseEstimate>* answers,
                          const std::function<void()>& when_tracked) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
    ctx.AddMetadata("x-session-id", "lagged");
    auto rw = stub_->Track(&ctx);
    std::thread writer([&] {
      for (int f = from; f < to; ++f) {
        v1::Frame frame;
        frame.set_frame_index(f);
        frame.set_jpeg(TestData().frames[f]);
        EXPECT_TRUE(rw->Write(frame));
      }
      if (half_close) rw->WritesDone();
    });
    std::thread drain;
    for (v1::PoseEstimate e; rw->Read(&e);) {
      answers->push_back(e);
      // The answer of `to` - 1 - K comes once every frame is tracked.
      if (e.frame_index() == to - 1 - kLag && when_tracked)
        drain = std::thread(when_tracked);
    }
    writer.join();
    if (drain.joinable()) drain.join();
    return rw->Finish();
  };
  std::vector<v1::PoseEstimate> before;
  const grpc::Status drained = stream(0, 10, false, &before, [&] {
    server_->Shutdown(std::chrono::milliseconds(2000));
  });
  EXPECT_EQ(drained.error_code(), grpc::StatusCode::UNAVAILABLE);
  ASSERT_EQ(before.size(), 10u);  // the held 7-9 too, before the end
  for (int f = 0; f < 10; ++f) {
    EXPECT_EQ(before[f].frame_index(), f);
    EXPECT_EQ(before[f].lag_frames(), std::min(kLag, 9 - f));
  }
  server_.reset();

  Start();
  v1::Session s;
  ASSERT_EQ(Get("lagged", &s), grpc::StatusCode::OK);
  EXPECT_EQ(s.last_frame_index(), 9);
  std::vector<v1::PoseEstimate> after;
  EXPECT_TRUE(stream(9, 15, true, &after, nullptr).ok());
  ASSERT_EQ(after.size(), 6u);
  EXPECT_EQ(after[0].SerializeAsString(), before[9].SerializeAsString());
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(after[k].frame_index(), 9 + k);
    EXPECT_FALSE(after[k].has_error()) << after[k].error().message();
  }
}

TEST_F(SnapshotTest, ASharedStoreHandsASessionOverOnFirstUse) {
  const std::vector<core::FrameResult> expected = Uninterrupted(40);
  Start(0, /*restore_on_start=*/false);
  Create("handed");
  ASSERT_EQ(Stream("handed", 0, 20).size(), 20u);
  server_->Shutdown(std::chrono::milliseconds(1000));  // the replica drains
  server_.reset();
  Start(0, /*restore_on_start=*/false);  // the replica the ring picks next
  EXPECT_TRUE(fs::exists(dir_ / "handed.snapshot"));  // not taken at start
  const std::vector<v1::PoseEstimate> after = Stream("handed", 20, 40);
  ASSERT_EQ(after.size(), 20u);
  for (int f = 20; f < 40; ++f) ExpectSame(after[f - 20], expected[f]);
  ASSERT_EQ(server_->sessions().FlushSnapshots(TestDeadline(10)), 0);
  EXPECT_FALSE(fs::exists(dir_ / "handed.snapshot"));  // taken on first use
}

TEST_F(SnapshotTest, PeriodicSnapshotsBoundWhatACrashLoses) {
  Start(/*every_frames=*/10);
  Create("periodic");
  ASSERT_EQ(Stream("periodic", 0, 25).size(), 25u);
  // Snapshots are written off the frames' path; wait for the writer.
  ASSERT_EQ(server_->sessions().FlushSnapshots(TestDeadline(10)), 0);
  // A crash leaves the last periodic snapshot (after frame 19) behind.
  const fs::path file = dir_ / "periodic.snapshot";
  ASSERT_TRUE(fs::exists(file));
  const std::string crashed = *core::ReadTextFile(file.string(), 1 << 28);
  server_.reset();
  ASSERT_TRUE(core::WriteTextFile(file.string(), crashed).ok());
  Start(/*every_frames=*/10);
  v1::Session s;
  ASSERT_EQ(Get("periodic", &s), grpc::StatusCode::OK);
  EXPECT_EQ(s.last_frame_index(), 19);
  const std::vector<core::FrameResult> expected = Uninterrupted(30);
  const std::vector<v1::PoseEstimate> after = Stream("periodic", 20, 30);
  ASSERT_EQ(after.size(), 10u);
  for (int f = 20; f < 30; ++f) ExpectSame(after[f - 20], expected[f]);
  // A closed session's snapshot goes with it.
  ASSERT_EQ(server_->sessions().FlushSnapshots(TestDeadline(10)), 0);
  ASSERT_TRUE(fs::exists(file));  // frame 29 was the 30th: a periodic one
  grpc::ClientContext ctx;
  v1::CloseSessionRequest close;
  close.set_session_id("periodic");
  ASSERT_TRUE(stub_->CloseSession(&ctx, close, &s).ok());
  ASSERT_EQ(server_->sessions().FlushSnapshots(TestDeadline(10)), 0);
  EXPECT_FALSE(fs::exists(file));
}

TEST_F(SnapshotTest, DamagedSnapshotsAreRefusedAndTheOthersRestored) {
  Start();
  Create("good");
  Create("victim");
  ASSERT_EQ(Stream("good", 0, 3).size(), 3u);
  ASSERT_EQ(Stream("victim", 0, 3).size(), 3u);
  server_->Shutdown(std::chrono::milliseconds(1000));
  server_.reset();
  const std::string victim =
      *core::ReadTextFile((dir_ / "victim.snapshot").string(), 1 << 28);
  struct Damage {
    std::string name, bytes;
  };
  std::string flipped = victim;
  flipped[flipped.size() / 2] ^= 0x40;
  std::string other_version = victim;
  other_version.replace(0, std::string("posestream-snapshot 1").size(),
                        "posestream-snapshot 9");
  const std::vector<Damage> damages = {
      {"truncated", victim.substr(0, victim.size() / 2)},
      {"flipped", flipped},
      {"version", other_version},
      {"garbage", "not a snapshot at all"},
      {"empty", ""},
  };
  fs::remove(dir_ / "victim.snapshot");
  for (const Damage& d : damages)
    ASSERT_TRUE(
        core::WriteTextFile((dir_ / (d.name + ".snapshot")).string(), d.bytes)
            .ok());
  Start();
  v1::Session s;
  EXPECT_EQ(Get("good", &s), grpc::StatusCode::OK);
  EXPECT_EQ(s.frames_processed(), 3);
  for (const Damage& d : damages) {
    EXPECT_TRUE(fs::exists(dir_ / (d.name + ".snapshot.refused"))) << d.name;
  }
  EXPECT_EQ(Get("victim", &s), grpc::StatusCode::NOT_FOUND);
}

TEST(SnapshotFileTest, DecodeNamesWhatIsWrong) {
  snapshot::v1::SessionSnapshot s;
  s.set_session_id("x");
  const std::string file = EncodeSnapshotFile(s);
  ASSERT_TRUE(DecodeSnapshotFile(file).ok());
  EXPECT_NE(DecodeSnapshotFile(file.substr(0, file.size() - 1))
                .status()
                .message()
                .find("truncated"),
            std::string::npos);
  std::string bad = file;
  bad.back() ^= 1;
  EXPECT_NE(DecodeSnapshotFile(bad).status().message().find("checksum"),
            std::string::npos);
  EXPECT_EQ(
      DecodeSnapshotFile("posestream-snapshot 2 00000000 0\n").status().code(),
      absl::StatusCode::kFailedPrecondition);
  EXPECT_FALSE(DecodeSnapshotFile("").ok());
}

TEST(SnapshotFileTest, ARequestGivenApartMakesTheSameSnapshot) {
  snapshot::v1::SessionSnapshot s;
  s.set_session_id("apart");
  s.set_owner("alice");
  s.set_last_frame_index(41);
  s.mutable_filter()->add_particles(0.5);
  const std::string request(300, 'r');  // a two-byte length
  snapshot::v1::SessionSnapshot whole = s;
  whole.set_create_request(request);
  absl::StatusOr<snapshot::v1::SessionSnapshot> apart =
      DecodeSnapshotFile(EncodeSnapshotFile(s, request));
  ASSERT_TRUE(apart.ok()) << apart.status();
  EXPECT_EQ(apart->create_request(), request);
  EXPECT_EQ(apart->SerializeAsString(), whole.SerializeAsString());
  EXPECT_EQ(DecodeSnapshotFile(EncodeSnapshotFile(s, ""))->SerializeAsString(),
            s.SerializeAsString());
}

// The session's own state beside the filter's goes into the snapshot and
// comes back: the silhouette box and the person's height (the solid-object
// test's scale).
TEST(SnapshotFileTest, TheSessionStateRoundTrips) {
  core::SessionState state;
  state.filter.rng.words = {1, 2, 3, 4};
  state.filter.particles = Eigen::MatrixXd::Constant(3, 2, 0.25);
  state.filter.weights = Eigen::VectorXd::Constant(2, 0.5);
  state.last_silhouette = cv::Rect(10, 20, 30, 40);
  state.person_height_px = 257;
  state.monitor.frames_lost = 6;
  state.filter.observed_travel.clock = 41;
  state.filter.observed_travel.points = {{39, {100, -20}}, {41, {130, -5}}};
  snapshot::v1::SessionSnapshot s;
  FillSnapshotState(state, &s);
  absl::StatusOr<core::SessionState> back = SessionStateOf(s);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->last_silhouette, state.last_silhouette);
  EXPECT_EQ(back->person_height_px, 257);
  EXPECT_EQ(back->monitor.frames_lost, 6);
  EXPECT_EQ(back->filter.particles, state.filter.particles);
  EXPECT_EQ(back->filter.observed_travel.clock, 41);
  ASSERT_EQ(back->filter.observed_travel.points.size(), 2u);
  EXPECT_EQ(back->filter.observed_travel.points[1].frame, 41);
  EXPECT_EQ(back->filter.observed_travel.points[1].floor_mm,
            Eigen::Vector2d(130, -5));
  // A point without both coordinates is damage, not an old snapshot.
  s.mutable_filter()->mutable_travel_floor_mm()->RemoveLast();
  EXPECT_FALSE(SessionStateOf(s).ok());
}

// Both monitors come back apart; a snapshot written with one monitor (before
// the recovery monitor) restores it into both, since it drove both.
TEST(SnapshotFileTest, BothMonitorsRoundTripAndAnOldSnapshotFillsBoth) {
  core::SessionState state;
  state.filter.rng.words = {1, 2, 3, 4};
  state.filter.particles = Eigen::MatrixXd::Constant(3, 2, 0.25);
  state.filter.weights = Eigen::VectorXd::Constant(2, 0.5);
  state.monitor.state = core::TrackState::kReacquiring;
  state.monitor.good_streak = 1;
  state.recovery_monitor.state = core::TrackState::kLost;
  state.recovery_monitor.bad_streak = 5;
  snapshot::v1::SessionSnapshot s;
  FillSnapshotState(state, &s);
  absl::StatusOr<core::SessionState> back = SessionStateOf(s);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->monitor.state, core::TrackState::kReacquiring);
  EXPECT_EQ(back->monitor.good_streak, 1);
  EXPECT_EQ(back->recovery_monitor.state, core::TrackState::kLost);
  EXPECT_EQ(back->recovery_monitor.bad_streak, 5);

  s.clear_recovery_monitor();
  back = SessionStateOf(s);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->recovery_monitor.state, core::TrackState::kReacquiring);
  EXPECT_EQ(back->recovery_monitor.good_streak, 1);

  s.mutable_recovery_monitor()->set_state(7);
  EXPECT_FALSE(SessionStateOf(s).ok());
}

}  // namespace
}  // namespace posestream::server
