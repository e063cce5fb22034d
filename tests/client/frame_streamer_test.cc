// StreamFrames against a scripted server: which stream endings it retries.
#include "client/frame_streamer.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>

#include "posestream/v1/tracker.grpc.pb.h"

namespace posestream::client {
namespace {

// Ends the first `refusals` Track calls at once with `refusal`, then answers
// every frame with its index.
class ScriptedTracker final : public v1::PoseTracker::Service {
 public:
  ScriptedTracker(grpc::StatusCode refusal, int refusals)
      : refusal_(refusal), refusals_(refusals) {}

  grpc::Status Track(
      grpc::ServerContext*,
      grpc::ServerReaderWriter<v1::PoseEstimate, v1::Frame>* stream) override {
    if (calls_++ < refusals_) return grpc::Status(refusal_, "scripted");
    v1::Frame frame;
    while (stream->Read(&frame)) {
      v1::PoseEstimate answer;
      answer.set_frame_index(frame.frame_index());
      if (!stream->Write(answer)) break;
    }
    return grpc::Status::OK;
  }
  int calls() const { return calls_; }

 private:
  const grpc::StatusCode refusal_;
  const int refusals_;
  std::atomic<int> calls_{0};
};

class FrameStreamerTest : public testing::Test {
 protected:
  void Serve(grpc::StatusCode refusal, int refusals) {
    tracker_ = std::make_unique<ScriptedTracker>(refusal, refusals);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port);
    builder.RegisterService(tracker_.get());
    server_ = builder.BuildAndStart();
    ASSERT_GT(port, 0);
    connection_ =
        std::move(*Connection::Open("127.0.0.1:" + std::to_string(port), {}));
  }
  StreamResult Stream() {
    JpegFrames frames;
    for (int i = 0; i < 5; ++i) {
      frames.indices.push_back(i);
      frames.jpeg.push_back("frame " + std::to_string(i));
    }
    StreamOptions o;
    o.max_reconnects = 3;
    o.deadline = std::chrono::seconds(30);
    return StreamFrames(*connection_, "s", frames, o);
  }
  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
  }

  std::unique_ptr<ScriptedTracker> tracker_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<Connection> connection_;
};

// A server from before issue 21 refused a session whose previous stream it
// had not let go of yet: the client tries again and gets every answer.
TEST_F(FrameStreamerTest, ABusySessionOfAnOlderServerIsTriedAgain) {
  Serve(grpc::StatusCode::FAILED_PRECONDITION, 2);
  const StreamResult r = Stream();
  EXPECT_TRUE(r.status.ok()) << r.status;
  EXPECT_EQ(r.reconnects, 2);
  ASSERT_EQ(r.frames.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(r.frames[i].frame_index, i);
}

// ABORTED means another stream of the session took over: trying again would
// take the session back from it, so the client stops.
TEST_F(FrameStreamerTest, ATakenOverStreamIsNotTriedAgain) {
  Serve(grpc::StatusCode::ABORTED, 1);
  const StreamResult r = Stream();
  EXPECT_EQ(r.status.code(), absl::StatusCode::kAborted) << r.status;
  EXPECT_EQ(r.reconnects, 0);
  EXPECT_EQ(tracker_->calls(), 1);
}

// The retries are bounded.
TEST_F(FrameStreamerTest, RetriesStopAtTheirLimit) {
  Serve(grpc::StatusCode::FAILED_PRECONDITION, 100);
  const StreamResult r = Stream();
  EXPECT_EQ(r.status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(r.reconnects, 3);
  EXPECT_EQ(tracker_->calls(), 4);
}

}  // namespace
}  // namespace posestream::client
