// The service on a real channel: an in-process server on 127.0.0.1 and a client
// stub.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/health_check.h"
#include "core/formats/humaneva.h"
#include "core/tracking/tracking_session.h"
#include "posestream/v1/tracker.grpc.pb.h"
#include "proto/proto_conversion.h"
#include "server/tracker_server.h"
#include "tests/server/loopback_http.h"
#include "tests/server/service_test_data.h"
#include "tests/server/tcp_relay.h"

namespace posestream::server {
namespace {

using std::chrono::milliseconds;

class ServerTest : public LocalServiceTest {
 protected:
  void SetUp() override { StartLocalService(); }

  std::string Create(const std::string& id, int particles = 60) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(30));
    v1::Session s;
    const grpc::Status st =
        stub_->CreateSession(&ctx, Request(id, particles), &s);
    EXPECT_TRUE(st.ok()) << st.error_message();
    return s.session_id();
  }

  struct Stream {
    std::unique_ptr<grpc::ClientContext> ctx;
    std::unique_ptr<grpc::ClientReaderWriter<v1::Frame, v1::PoseEstimate>> rw;
  };
  Stream Open(const std::string& id) {
    Stream s;
    s.ctx = std::make_unique<grpc::ClientContext>();
    s.ctx->AddMetadata("x-session-id", id);
    s.ctx->set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
    s.rw = stub_->Track(s.ctx.get());
    return s;
  }
  static v1::PoseEstimate Send(Stream& s, int64_t index,
                               const std::string& jpeg) {
    v1::Frame f;
    f.set_frame_index(index);
    f.set_jpeg(jpeg);
    EXPECT_TRUE(s.rw->Write(f));
    v1::PoseEstimate e;
    EXPECT_TRUE(s.rw->Read(&e));
    return e;
  }
  static grpc::Status Close(Stream& s) {
    s.rw->WritesDone();
    return s.rw->Finish();
  }
  // What TrackerServer::Start says to `o` (on a free port).
  static absl::StatusCode StartCode(TrackerServer::Options o) {
    o.address = "127.0.0.1:0";
    return TrackerServer::Start(o, {{"walking", TestData().model}})
        .status()
        .code();
  }
  // grpc.health.v1 for the whole server: true SERVING, false NOT_SERVING.
  bool Health() {
    absl::StatusOr<bool> serving = client::CheckServing(
        "127.0.0.1:" + std::to_string(server_->port()),
        client::ClientSecurity{}, std::chrono::milliseconds(5000));
    EXPECT_TRUE(serving.ok()) << serving.status();
    return serving.value_or(false);
  }
};

TEST_F(ServerTest, HundredFramesInOrderEqualToOffline) {
  const std::string id = Create("hundred");
  auto offline = Offline();
  Stream s = Open(id);
  for (int f = 0; f < 100; ++f) {
    const v1::PoseEstimate e = Send(s, f, TestData().frames[f]);
    ExpectSame(e, *offline->ProcessJpeg(f, TestData().frames[f]));
    EXPECT_GT(e.stats().particles_evaluated(), 0);
  }
  EXPECT_TRUE(Close(s).ok());
  grpc::ClientContext ctx;
  v1::GetSessionRequest get;
  get.set_session_id(id);
  v1::Session info;
  ASSERT_TRUE(stub_->GetSession(&ctx, get, &info).ok());
  EXPECT_EQ(info.frames_processed(), 100);
  EXPECT_EQ(info.last_frame_index(), 99);
}

// A client that writes all its frames before reading: the stream reads ahead
// and each session makes the next frame's evidence beside the filter step. The
// answers are the offline tracker's, in order.
TEST_F(ServerTest, FramesWrittenAheadGetTheOfflineAnswersInOrder) {
  const std::string id = Create("ahead");
  auto offline = Offline();
  Stream s = Open(id);
  const int n = 30;
  std::thread writer([&] {
    for (int f = 0; f < n; ++f) {
      v1::Frame frame;
      frame.set_frame_index(f);
      frame.set_jpeg(TestData().frames[f]);
      EXPECT_TRUE(s.rw->Write(frame));
    }
    s.rw->WritesDone();
  });
  for (int f = 0; f < n; ++f) {
    v1::PoseEstimate e;
    ASSERT_TRUE(s.rw->Read(&e));
    ExpectSame(e, *offline->ProcessJpeg(f, TestData().frames[f]));
  }
  writer.join();
  EXPECT_TRUE(s.rw->Finish().ok());
}

// The look-ahead is only a cache: a right, a wrong or a broken next frame
// leaves every answer as a session without look-ahead gives it.
TEST(TrackingSessionTest, LookAheadNeverChangesAnAnswer) {
  const auto& frames = TestData().frames;
  auto plain = Offline(), right = Offline(), wrong = Offline(),
       broken = Offline();
  for (int f = 0; f < 12; ++f) {
    const core::FrameResult expected = *plain->ProcessJpeg(f, frames[f]);
    const std::pair<core::TrackingSession*, std::string> runs[] = {
        {right.get(), frames[f + 1]},
        {wrong.get(), frames[f + 7]},
        {broken.get(), "not a JPEG"}};
    for (const auto& [session, next] : runs) {
      absl::StatusOr<core::FrameResult> r =
          session->ProcessJpeg(f, frames[f], next);
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_EQ(r->estimate.joints, expected.estimate.joints) << "frame " << f;
    }
  }
  // A frame refused at decode is refused the same way when it was looked at
  // ahead, and leaves the session as it was.
  absl::StatusOr<core::FrameResult> refused =
      broken->ProcessJpeg(12, "not a JPEG");
  EXPECT_EQ(refused.status(), plain->ProcessJpeg(12, "not a JPEG").status());
}

TEST_F(ServerTest, BadFramesGetErrorsAndLeaveTheFilterAsItWas) {
  const std::string id = Create("bad");
  const auto& frames = TestData().frames;
  cv::Mat small;
  cv::resize(*core::JpegDecoder({}).Decode(frames[2]), small, {320, 240});
  std::vector<uint8_t> png;
  cv::imencode(".png", small, png);
  // A tiny JPEG whose header declares 16000x16000 (the SOF0 height and width
  // bytes patched).
  std::string huge = Jpeg(cv::Mat(8, 8, CV_8UC3, cv::Scalar(50, 60, 70)));
  const std::size_t sof = huge.find("\xff\xc0");
  ASSERT_NE(sof, std::string::npos);
  huge[sof + 5] = huge[sof + 7] = static_cast<char>(0x3e);
  huge[sof + 6] = huge[sof + 8] = static_cast<char>(0x80);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"corrupt", frames[2].substr(0, frames[2].size() / 3)},
      {"empty", ""},
      {"not a JPEG", "hello, world"},
      {"PNG", std::string(png.begin(), png.end())},
      {"wrong size", Jpeg(small)},
      {"16000x16000", huge},
  };
  auto offline = Offline();
  Stream s = Open(id);
  for (int f = 0; f < 2; ++f)
    ExpectSame(Send(s, f, frames[f]), *offline->ProcessJpeg(f, frames[f]));
  for (const auto& [what, bytes] : bad) {
    const v1::PoseEstimate e = Send(s, 2, bytes);
    EXPECT_TRUE(e.has_error()) << what;
    EXPECT_EQ(e.error().code(), grpc::StatusCode::INVALID_ARGUMENT) << what;
    EXPECT_FALSE(e.error().message().empty()) << what;
  }
  const v1::PoseEstimate repeated =
      Send(s, 1, frames[2]);  // an index that does not increase
  EXPECT_TRUE(repeated.has_error());
  EXPECT_NE(repeated.error().message().find("does not follow"),
            std::string::npos);
  // The last frame again, the same bytes: a retry after a lost answer gets
  // that answer again, and the filter does not step.
  // So does an earlier frame whose answer is still kept; other bytes under a
  // kept index are a new frame that does not follow.
  const v1::PoseEstimate retried = Send(s, 1, frames[1]);
  ASSERT_FALSE(retried.has_error()) << retried.error().message();
  EXPECT_EQ(retried.frame_index(), 1);
  const v1::PoseEstimate first = Send(s, 0, frames[0]);
  ASSERT_FALSE(first.has_error()) << first.error().message();
  EXPECT_EQ(first.frame_index(), 0);
  EXPECT_TRUE(Send(s, 0, frames[3]).has_error());
  for (int f = 2; f < 5; ++f)
    ExpectSame(Send(s, f, frames[f]), *offline->ProcessJpeg(f, frames[f]));
  EXPECT_TRUE(Close(s).ok());
}

TEST_F(ServerTest, StreamLevelFailures) {
  Stream unknown = Open("nobody");
  v1::Frame f;
  unknown.rw->Write(f);
  EXPECT_EQ(Close(unknown).error_code(), grpc::StatusCode::NOT_FOUND);

  // A second stream of the session's owner takes over: it is served, and the
  // first ends with ABORTED.
  const std::string id = Create("busy");
  Stream first = Open(id);
  Send(first, 0, TestData().frames[0]);
  Stream second = Open(id);
  const v1::PoseEstimate taken_over = Send(second, 1, TestData().frames[1]);
  EXPECT_FALSE(taken_over.has_error()) << taken_over.error().message();
  v1::PoseEstimate none;
  EXPECT_FALSE(first.rw->Read(&none));
  const grpc::Status first_end = first.rw->Finish();
  EXPECT_EQ(first_end.error_code(), grpc::StatusCode::ABORTED)
      << first_end.error_message();
  EXPECT_TRUE(Close(second).ok());

  grpc::ClientContext ctx;
  v1::Session s;
  v1::CreateSessionRequest other = Request("busy");
  other.mutable_tracker()->set_num_particles(61);
  EXPECT_EQ(stub_->CreateSession(&ctx, other, &s).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
  grpc::ClientContext ctx2;
  EXPECT_TRUE(stub_->CreateSession(&ctx2, Request("busy"), &s)
                  .ok());  // identical: idempotent
  EXPECT_EQ(s.session_id(), "busy");
}

TEST_F(ServerTest, SessionLimitGivesResourceExhausted) {
  TrackerServer::Options o;
  o.sessions.max_sessions = 2;
  server_.reset();
  StartLocalService(o);
  Create("a");
  Create("b");
  grpc::ClientContext ctx;
  v1::Session s;
  EXPECT_EQ(stub_->CreateSession(&ctx, Request("c"), &s).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  grpc::ClientContext close_ctx;
  v1::CloseSessionRequest close;
  close.set_session_id("a");
  ASSERT_TRUE(stub_->CloseSession(&close_ctx, close, &s).ok());
  Create("c");
}

TEST_F(ServerTest, CreationsBeyondThePendingLimitAreRefusedAndTheRestServed) {
  TrackerServer::Options o;
  o.max_pending_creates = 1;
  server_.reset();
  StartLocalService(o);
  // A slow creation (120 background frames to learn) holds the one place...
  v1::CreateSessionRequest slow = Request("slow");
  while (slow.background_jpeg_size() < 120)
    slow.add_background_jpeg(
        TestData().background[slow.background_jpeg_size() %
                              TestData().background.size()]);
  grpc::ClientContext slow_ctx;
  slow_ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
  v1::Session slow_session;
  std::mutex mu;
  std::condition_variable cv;
  std::optional<grpc::Status> slow_status;
  stub_->async()->CreateSession(&slow_ctx, &slow, &slow_session,
                                [&](grpc::Status st) {
                                  std::lock_guard<std::mutex> lock(mu);
                                  slow_status = std::move(st);
                                  cv.notify_all();
                                });
  const auto give_up = std::chrono::steady_clock::now() + TestDeadline(30);
  while (server_->pending_creates() == 0 && !slow_status &&
         std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_EQ(server_->pending_creates(), 1) << "the slow creation never started";
  // ...so that one more is refused at once, naming the limit.
  grpc::ClientContext ctx;
  v1::Session s;
  const grpc::Status refused =
      stub_->CreateSession(&ctx, Request("refused"), &s);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << refused.error_message();
  EXPECT_NE(refused.error_message().find("being created"), std::string::npos)
      << refused.error_message();
  {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return slow_status.has_value(); });
  }
  EXPECT_TRUE(slow_status->ok()) << slow_status->error_message();
  EXPECT_EQ(slow_session.session_id(), "slow");
  EXPECT_EQ(server_->pending_creates(), 0);
  Create("after");  // the place is free again
  EXPECT_EQ(server_->sessions().active_sessions(), 2);
}

TEST_F(ServerTest, BadCreationOptionsAreRefusedAtStart) {
  for (const auto& [nice, pending] :
       {std::pair{-2, 8}, std::pair{20, 8}, std::pair{10, 0}}) {
    TrackerServer::Options o;
    o.create_nice = nice;
    o.max_pending_creates = pending;
    o.address = "127.0.0.1:0";
    const absl::StatusOr<std::unique_ptr<TrackerServer>> s =
        TrackerServer::Start(o, {{"walking", TestData().model}});
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument)
        << nice << " " << pending;
  }
}

// By default creations yield the cores to frames only under a frame budget.
TEST_F(ServerTest, CreationsYieldToFramesUnderABudgetByDefault) {
  for (const auto& [nice, budget_ms, expected] :
       {std::tuple{TrackerServer::Options::kCreateNiceAuto, 0.0, 0},
        std::tuple{TrackerServer::Options::kCreateNiceAuto, 16.0, 19},
        std::tuple{5, 16.0, 5}, std::tuple{0, 16.0, 0}}) {
    TrackerServer::Options o;
    o.create_nice = nice;
    o.sessions.budget.frame_budget_ms = budget_ms;
    o.address = "127.0.0.1:0";
    absl::StatusOr<std::unique_ptr<TrackerServer>> s =
        TrackerServer::Start(o, {{"walking", TestData().model}});
    ASSERT_TRUE(s.ok()) << s.status();
    EXPECT_EQ((*s)->creation_nice(), expected) << nice << " " << budget_ms;
    (*s)->Shutdown(std::chrono::milliseconds(0));
  }
}

TEST_F(ServerTest, ReconnectingContinuesTheSession) {
  const std::string id = Create("again");
  auto offline = Offline();
  const auto& frames = TestData().frames;
  {
    Stream s = Open(id);
    for (int f = 0; f < 5; ++f)
      ExpectSame(Send(s, f, frames[f]), *offline->ProcessJpeg(f, frames[f]));
    s.ctx->TryCancel();  // the client goes away mid-stream
    s.rw->Finish();
  }
  // The cancelled stream's end reaches the server asynchronously; a stream
  // opened at once takes over from it if it is still there.
  Stream s = Open(id);
  for (int k = 5; k < 10; ++k)
    ExpectSame(Send(s, k, frames[k]), *offline->ProcessJpeg(k, frames[k]));
  EXPECT_TRUE(Close(s).ok());
}

// A client that ends a stream normally (every answer read, status OK) and at
// once opens the next one on the same session is served, however busy the
// machine: the finished stream lets go of the session before its status goes
// out (issue 21: refused with FAILED_PRECONDITION in 3 of 4 runs under load,
// as the server let go only in OnDone). Two threads spin beside it.
TEST_F(ServerTest, BackToBackStreamsUnderACpuHogAreNeverRefused) {
  const std::string id = Create("back-to-back", 10);
  std::atomic<bool> stop{false};
  std::vector<std::thread> hogs;
  for (int i = 0; i < 2; ++i) {
    hogs.emplace_back([&stop] {
      volatile uint64_t spins = 0;
      while (!stop.load(std::memory_order_relaxed)) spins = spins + 1;
    });
  }
  constexpr int kStreams = 200;
  int refused = 0;
  std::string first_refusal;
  for (int k = 0; k < kStreams; ++k) {
    Stream s = Open(id);
    v1::Frame f;
    f.set_frame_index(k);
    f.set_jpeg(TestData().frames[k % TestData().frames.size()]);
    v1::PoseEstimate e;
    const bool answered = s.rw->Write(f) && s.rw->Read(&e);
    const grpc::Status st = Close(s);
    if (!answered || !st.ok()) {
      if (refused++ == 0)
        first_refusal = absl::StrCat("stream ", k, ": ", st.error_code(), " ",
                                     st.error_message());
    } else {
      EXPECT_FALSE(e.has_error()) << e.error().message();
    }
  }
  stop = true;
  for (std::thread& t : hogs) t.join();
  std::printf("back-to-back streams refused: %d of %d\n", refused, kStreams);
  EXPECT_EQ(refused, 0) << first_refusal;
}

// A network drop: the client's connection goes silent mid-stream (no FIN, no
// RST, no HTTP/2 goodbye), so the server still holds the old stream. A client
// that reconnects at once is served, and the frames it never got answers for
// are not lost: it sends them again, the ones the session had tracked get
// their answers again (the filter does not step twice), and tracking goes on
// from the first frame the session had not tracked.
TEST_F(ServerTest, ADroppedConnectionIsTakenOverAtOnceAndLosesNoFrame) {
  const std::string id = Create("dropped");
  auto offline = Offline();
  const auto& frames = TestData().frames;
  std::vector<core::FrameResult> expected;
  for (int f = 0; f < 10; ++f)
    expected.push_back(*offline->ProcessJpeg(f, frames[f]));
  TcpRelay relay(server_->port());
  auto lossy = v1::PoseTracker::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(relay.port()),
                          grpc::InsecureChannelCredentials()));
  grpc::ClientContext lossy_ctx;
  lossy_ctx.AddMetadata("x-session-id", id);
  lossy_ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
  auto lossy_rw = lossy->Track(&lossy_ctx);
  for (int f = 0; f < 5; ++f) {
    v1::Frame frame;
    frame.set_frame_index(f);
    frame.set_jpeg(frames[f]);
    ASSERT_TRUE(lossy_rw->Write(frame));
    v1::PoseEstimate e;
    ASSERT_TRUE(lossy_rw->Read(&e));
    ExpectSame(e, expected[f]);
  }
  // Two more frames go out and are tracked; then the network goes silent
  // before the client has read their answers.
  for (int f = 5; f < 7; ++f) {
    v1::Frame frame;
    frame.set_frame_index(f);
    frame.set_jpeg(frames[f]);
    ASSERT_TRUE(lossy_rw->Write(frame));
  }
  v1::GetSessionRequest get;
  get.set_session_id(id);
  v1::Session info;
  const auto give_up = std::chrono::steady_clock::now() + TestDeadline(30);
  do {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub_->GetSession(&ctx, get, &info).ok());
    if (info.last_frame_index() == 6) break;
    std::this_thread::sleep_for(milliseconds(5));
  } while (std::chrono::steady_clock::now() < give_up);
  ASSERT_EQ(info.last_frame_index(), 6);
  relay.Freeze();
  // At once, on a new connection: every frame without an answer, and on.
  Stream s = Open(id);
  for (int f = 5; f < 10; ++f) ExpectSame(Send(s, f, frames[f]), expected[f]);
  EXPECT_TRUE(Close(s).ok());
  grpc::ClientContext ctx;
  ASSERT_TRUE(stub_->GetSession(&ctx, get, &info).ok());
  EXPECT_EQ(info.frames_processed(), 10);  // 5 and 6 were tracked once
  EXPECT_NE(
      server_->metrics().Text().find("posestream_streams_superseded_total 1"),
      std::string::npos);
  lossy_ctx.TryCancel();  // completes locally; the relay is silent
  lossy_rw->Finish();
}

// With a smoothing lag K the answers stay one per frame and in order, frame t's
// coming once frame t + K is in. When the connection drops, the frames whose
// answers were held are answered to the stream that takes the session over
// (smoothed with what was tracked, lag_frames < K), so none is lost or refused.
TEST_F(ServerTest, ALaggedSessionLosesNoHeldAnswerWhenItsConnectionDrops) {
  constexpr int kLag = 3;
  v1::CreateSessionRequest request = Request("lagged");
  request.mutable_tracker()->set_smoothing_lag(kLag);
  {
    grpc::ClientContext ctx;
    v1::Session out;
    ASSERT_TRUE(stub_->CreateSession(&ctx, request, &out).ok());
  }
  const auto& frames = TestData().frames;
  TcpRelay relay(server_->port());
  auto lossy = v1::PoseTracker::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(relay.port()),
                          grpc::InsecureChannelCredentials()));
  grpc::ClientContext lossy_ctx;
  lossy_ctx.AddMetadata("x-session-id", "lagged");
  lossy_ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
  auto lossy_rw = lossy->Track(&lossy_ctx);
  std::vector<v1::PoseEstimate> answers;
  for (int f = 0; f < 8; ++f) {
    v1::Frame frame;
    frame.set_frame_index(f);
    frame.set_jpeg(frames[f]);
    ASSERT_TRUE(lossy_rw->Write(frame));
    if (f < kLag) continue;  // nothing is answered before frame K is in
    ASSERT_TRUE(lossy_rw->Read(&answers.emplace_back()));
    EXPECT_EQ(answers.back().frame_index(), f - kLag);
    EXPECT_EQ(answers.back().lag_frames(), kLag);
  }
  relay.Freeze();  // frames 5-7 tracked, their answers held
  Stream s = Open("lagged");
  std::thread writer([&] {
    for (int f = 5; f < 12; ++f) {
      v1::Frame frame;
      frame.set_frame_index(f);
      frame.set_jpeg(frames[f]);
      EXPECT_TRUE(s.rw->Write(frame));
    }
    s.rw->WritesDone();
  });
  for (v1::PoseEstimate e; s.rw->Read(&e);) answers.push_back(e);
  writer.join();
  EXPECT_TRUE(s.rw->Finish().ok());
  ASSERT_EQ(answers.size(), 12u);
  for (int f = 0; f < 12; ++f) {
    EXPECT_EQ(answers[f].frame_index(), f);
    EXPECT_FALSE(answers[f].has_error()) << f << answers[f].error().message();
  }
  // 5, 6 and 7 were answered when the old stream gave way, with what had been
  // tracked by then; the half-close answered the last three alike.
  EXPECT_EQ(answers[5].lag_frames(), 2);
  EXPECT_EQ(answers[7].lag_frames(), 0);
  EXPECT_EQ(answers[8].lag_frames(), kLag);
  EXPECT_EQ(answers[11].lag_frames(), 0);
  lossy_ctx.TryCancel();
  lossy_rw->Finish();
}

TEST_F(ServerTest, SmoothingLagsBeyondTheLimitsAreRefused) {
  const auto create = [&](int lag) {
    v1::CreateSessionRequest r = Request("");
    r.mutable_tracker()->set_smoothing_lag(lag);
    grpc::ClientContext ctx;
    v1::Session out;
    return stub_->CreateSession(&ctx, r, &out);
  };
  const grpc::Status too_long = create(11);  // the default limit is 10
  EXPECT_EQ(too_long.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(too_long.error_message().find("max_smoothing_lag"),
            std::string::npos);
  EXPECT_EQ(create(-1).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(create(10).ok());

  TrackerServer::Options o;
  o.address = "127.0.0.1:0";
  o.sessions.snapshot_dir = testing::TempDir() + "/lag_snapshots";
  o.sessions.snapshot_every_frames = 10;
  // Empty: the drain below writes its sessions here, and a later run of this
  // test on the same machine would restore them (16 runs fill the server).
  std::filesystem::remove_all(o.sessions.snapshot_dir);
  std::filesystem::create_directories(o.sessions.snapshot_dir);
  StartLocalService(o);
  const grpc::Status periodic = create(2);
  EXPECT_EQ(periodic.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(periodic.error_message().find("snapshot_every_frames"),
            std::string::npos);
  EXPECT_TRUE(create(0).ok());

  for (const int bad : {-1, core::FixedLagSmoother::kMaxLag + 1}) {
    TrackerServer::Options refused;
    refused.sessions.max_smoothing_lag = bad;
    EXPECT_EQ(StartCode(refused), absl::StatusCode::kInvalidArgument) << bad;
  }
}

// --max_prediction_steps reaches every session: a frame 10^9 indices ahead
// is answered as one 2 ahead when the limit is 2, and out-of-range limits are
// refused at start.
TEST_F(ServerTest, AFrameFarAheadIsPredictedAtMostMaxPredictionSteps) {
  TrackerServer::Options o;
  o.sessions.max_prediction_steps = 2;
  server_.reset();
  StartLocalService(o);
  const auto& frames = TestData().frames;
  const auto third_pose = [&](const std::string& id, int64_t third_index) {
    Stream s = Open(Create(id));
    Send(s, 0, frames[0]);
    Send(s, 1, frames[1]);
    const v1::PoseEstimate e = Send(s, third_index, frames[2]);
    EXPECT_FALSE(e.has_error()) << e.error().message();
    EXPECT_EQ(e.frame_index(), third_index);
    EXPECT_TRUE(Close(s).ok());
    return e.pose().SerializeAsString();
  };
  EXPECT_EQ(third_pose("far", 1000000001), third_pose("near", 3));
  for (int bad : {0, 100001}) {
    TrackerServer::Options refused;
    refused.sessions.max_prediction_steps = bad;
    EXPECT_EQ(StartCode(refused), absl::StatusCode::kInvalidArgument) << bad;
  }
}

// A session keeps the answers of its last `answers_kept` tracked frames: a
// frame sent again within them gets its answer again, an older one is a frame
// that does not follow.
TEST_F(ServerTest, AnswersAreKeptForTheLastFramesOnly) {
  TrackerServer::Options o;
  o.sessions.answers_kept = 2;
  server_.reset();
  StartLocalService(o);
  const std::string id = Create("kept");
  const auto& frames = TestData().frames;
  Stream s = Open(id);
  std::vector<v1::PoseEstimate> answers;
  for (int f = 0; f < 5; ++f) answers.push_back(Send(s, f, frames[f]));
  const v1::PoseEstimate again = Send(s, 3, frames[3]);
  ASSERT_FALSE(again.has_error()) << again.error().message();
  EXPECT_EQ(again.SerializeAsString(), answers[3].SerializeAsString());
  const v1::PoseEstimate gone = Send(s, 2, frames[2]);
  EXPECT_TRUE(gone.has_error());
  EXPECT_NE(gone.error().message().find("does not follow"), std::string::npos)
      << gone.error().message();
  EXPECT_TRUE(Close(s).ok());
  for (int kept : {0, 100001}) {
    TrackerServer::Options bad;
    bad.sessions.answers_kept = kept;
    EXPECT_EQ(StartCode(bad), absl::StatusCode::kInvalidArgument) << kept;
  }
}

TEST_F(ServerTest, IdleSessionIsReaped) {
  TrackerServer::Options o;
  o.sessions.session_ttl = milliseconds(200);
  o.reap_interval = milliseconds(50);
  server_.reset();
  StartLocalService(o);
  const std::string id = Create("idle");
  v1::GetSessionRequest get;
  get.set_session_id(id);
  v1::Session s;
  grpc::Status st;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  do {
    std::this_thread::sleep_for(milliseconds(50));
    grpc::ClientContext ctx;
    st = stub_->GetSession(&ctx, get, &s);
  } while (st.ok() && std::chrono::steady_clock::now() < until);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(ServerTest, EightConcurrentStreams) {
  std::vector<std::string> ids;
  for (int i = 0; i < 8; ++i)
    ids.push_back(Create("many" + std::to_string(i), 30));
  std::vector<std::thread> clients;
  std::atomic<int> answered{0}, failed{0};
  for (const std::string& id : ids) {
    clients.emplace_back([&, id] {
      Stream s = Open(id);
      for (int f = 0; f < 20; ++f) {
        const v1::PoseEstimate e = Send(s, f, TestData().frames[f]);
        (e.has_error() ? failed : answered)++;
      }
      if (!Close(s).ok()) failed++;
    });
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(answered, 160);
  EXPECT_EQ(failed, 0);
}

TEST_F(ServerTest, MetricsAreServedAsPrometheusText) {
  TrackerServer::Options o;
  o.metrics_address = "127.0.0.1:0";
  server_.reset();
  StartLocalService(o);
  const std::string id = Create("metered");
  Stream s = Open(id);
  Send(s, 0, TestData().frames[0]);
  Send(s, 1, "not a jpeg");
  Send(s, 1, TestData().frames[1]);
  EXPECT_TRUE(Close(s).ok());
  const std::string text = server_->metrics().Text();
  EXPECT_NE(text.find("posestream_frames_total 2"), std::string::npos) << text;
  EXPECT_NE(
      text.find("posestream_frame_errors_total{reason=\"INVALID_ARGUMENT\"} 1"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("posestream_active_sessions 1"), std::string::npos);
  EXPECT_NE(
      text.find("posestream_stage_latency_seconds_bucket{stage=\"filter\""),
      std::string::npos);
  const int port = server_->metrics_port();
  ASSERT_GT(port, 0);
  const std::string http = LoopbackGet(port, "/metrics");
  EXPECT_NE(http.find("200 OK"), std::string::npos) << http.substr(0, 200);
  EXPECT_NE(http.find("posestream_particles_evaluated_total"),
            std::string::npos);
}

// A budget no frame can meet: every answer after the first is tracked with
// fewer particles, at once at the floor (a latency a thousand times the budget
// sheds all it may), and says so; nothing is dropped; the shedding is counted.
// Without a budget every frame keeps the session's count.
TEST_F(ServerTest, AFrameBudgetShedsParticlesDownToItsFloorAndDropsNothing) {
  TrackerServer::Options o;
  o.sessions.budget.frame_budget_ms = 1e-3;
  o.sessions.budget.min_particles = 20;
  server_.reset();
  StartLocalService(o);
  const std::string id = Create("budgeted", 60);
  const std::vector<v1::PoseEstimate> answers = StreamFrames(*stub_, id, 0, 12);
  ASSERT_EQ(answers.size(), 12u);
  EXPECT_EQ(answers[0].stats().particles_used(), 60);
  EXPECT_EQ(answers[1].stats().particles_used(), 20);
  for (std::size_t f = 0; f < answers.size(); ++f) {
    EXPECT_FALSE(answers[f].has_error()) << f;
    EXPECT_GE(answers[f].stats().particles_used(), 20) << f;
  }
  EXPECT_EQ(answers.back().stats().particles_used(), 20);
  const std::string text = server_->metrics().Text();
  EXPECT_NE(text.find("posestream_frames_shed_total 11"), std::string::npos)
      << text;
  // A session created while the others are shed starts where they are.
  const std::string later = Create("later", 60);
  const std::vector<v1::PoseEstimate> first = StreamFrames(*stub_, later, 0, 1);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].stats().particles_used(), 20);
  // Without one (the default) nothing is shed.
  server_.reset();
  StartLocalService();
  const std::string plain = Create("unbudgeted", 60);
  for (const v1::PoseEstimate& e : StreamFrames(*stub_, plain, 0, 4))
    EXPECT_EQ(e.stats().particles_used(), 60);
  EXPECT_NE(server_->metrics().Text().find("posestream_frames_shed_total 0"),
            std::string::npos);
}

TEST_F(ServerTest, RefusesOversizedMessagesAndTooManyBackgroundFrames) {
  TrackerServer::Options o;
  o.max_message_bytes = 64 * 1024;
  o.sessions.max_background_frames = 5;
  server_.reset();
  StartLocalService(o);
  grpc::ClientContext ctx;
  v1::Session s;
  // 20 background frames of ~30 KB: over the message limit.
  EXPECT_EQ(stub_->CreateSession(&ctx, Request("big"), &s).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  v1::CreateSessionRequest six = Request("six");
  six.mutable_background_jpeg()->DeleteSubrange(1,
                                                six.background_jpeg_size() - 1);
  for (int i = 0; i < 5; ++i)
    six.add_background_jpeg(six.background_jpeg(0).substr(0, 10));
  grpc::ClientContext ctx2;
  const grpc::Status st = stub_->CreateSession(&ctx2, six, &s);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("background JPEGs"), std::string::npos)
      << st.error_message();
}

// A fixed stream window (what bounds a flooding stream's memory, where BDP
// probing let one hold ~80 MB) must not stop large frames: at the smallest
// window allowed, 4 frames of the largest size (64 times the window each),
// written before any answer is read, are answered as offline.
TEST_F(ServerTest, TheSmallestStreamWindowStillCarriesMaximumSizeFrames) {
  TrackerServer::Options o;
  o.http2_stream_window_kb = 64;
  server_.reset();
  StartLocalService(o);
  const std::string id = Create("window");
  auto offline = Offline();
  Stream s = Open(id);
  std::vector<std::string> padded;
  for (int f = 0; f < 4; ++f) {
    // Zeros after the end-of-image marker, as the hostile soak's flooders do.
    padded.push_back(TestData().frames[f]);
    padded.back().resize(o.sessions.jpeg.max_bytes, '\0');
    v1::Frame frame;
    frame.set_frame_index(f);
    frame.set_jpeg(padded.back());
    ASSERT_TRUE(s.rw->Write(frame)) << f;
  }
  for (int f = 0; f < 4; ++f) {
    v1::PoseEstimate e;
    ASSERT_TRUE(s.rw->Read(&e)) << f;
    EXPECT_FALSE(e.has_error()) << e.error().message();
    ExpectSame(e, *offline->ProcessJpeg(f, padded[f]));
  }
  EXPECT_TRUE(Close(s).ok());
  for (const int kb : {-1, 32, 65537}) {
    TrackerServer::Options bad;
    bad.address = "127.0.0.1:0";
    bad.http2_stream_window_kb = kb;
    EXPECT_EQ(TrackerServer::Start(bad, {}).status().code(),
              absl::StatusCode::kInvalidArgument)
        << kb;
  }
}

TEST_F(ServerTest, KeepalivePingFloodsAreCutOff) {
  TrackerServer::Options o;
  o.min_ping_interval = std::chrono::milliseconds(5000);
  server_.reset();
  StartLocalService(o);
  const std::string id = Create("pinger");
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 100);
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 1000);
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  auto channel =
      grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(server_->port()),
                                grpc::InsecureChannelCredentials(), args);
  auto stub = v1::PoseTracker::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.AddMetadata("x-session-id", id);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  auto rw = stub->Track(&ctx);
  // An idle stream with a ping every 100 ms: the server answers with GOAWAY.
  v1::PoseEstimate e;
  EXPECT_FALSE(rw->Read(&e));
  EXPECT_EQ(rw->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST_F(ServerTest, ListsModels) {
  grpc::ClientContext ctx;
  v1::ListMotionModelsResponse r;
  ASSERT_TRUE(stub_->ListMotionModels(&ctx, {}, &r).ok());
  ASSERT_EQ(r.names_size(), 1);
  EXPECT_EQ(r.names(0), "walking");
}

TEST_F(ServerTest, ShutdownDrainsOpenStreamsWithinItsGrace) {
  EXPECT_EQ(Health(), true);  // SERVING
  const std::string id = Create("drain");
  Stream s = Open(id);
  Send(s, 0, TestData().frames[0]);
  const auto start = std::chrono::steady_clock::now();
  server_->BeginDrain();
  EXPECT_EQ(Health(), false);  // NOT_SERVING while draining
  v1::PoseEstimate e;
  EXPECT_FALSE(s.rw->Read(&e));  // the open stream ends
  EXPECT_EQ(s.rw->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  Stream late = Open(id);
  v1::Frame f;
  late.rw->Write(f);
  EXPECT_EQ(Close(late).error_code(), grpc::StatusCode::UNAVAILABLE);
  // A stream still open when the server stops: Shutdown returns within its
  // grace.
  Stream stuck = Open("nobody-but-open");
  std::thread stopper(
      [this] { server_->Shutdown(std::chrono::milliseconds(2000)); });
  stopper.join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(4));
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
  v1::Session info;
  EXPECT_FALSE(stub_->CreateSession(&ctx, Request("late"), &info).ok());
}

}  // namespace
}  // namespace posestream::server
