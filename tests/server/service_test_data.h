// The small generated dataset as a service test sends it: the model, 100
// JPEG frames of Walking_1 (C1) and a session request that starts from the
// ground truth.
#ifndef POSESTREAM_TESTS_SERVICE_TEST_DATA_H_
#define POSESTREAM_TESTS_SERVICE_TEST_DATA_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/formats/humaneva.h"
#include "core/formats/jpeg_decoder.h"
#include "core/formats/pose_csv.h"
#include "core/tracking/motion_model.h"
#include "core/tracking/tracking_session.h"
#include "posestream/v1/tracker.grpc.pb.h"
#include "proto/proto_conversion.h"
#include "server/tracker_server.h"

namespace posestream::server {

inline const std::string kDataset = POSESTREAM_TEST_DATASET;

// Call deadlines of the service tests, times POSESTREAM_TEST_DEADLINE_SCALE
// (scripts/sanitize sets it: ThreadSanitizer runs them 5-15 times slower).
inline int TestTimeScale() {
  const char* scale = std::getenv("POSESTREAM_TEST_DEADLINE_SCALE");
  return scale ? std::max(1, std::atoi(scale)) : 1;
}
inline std::chrono::seconds TestDeadline(int seconds) {
  return std::chrono::seconds(seconds * TestTimeScale());
}

inline std::string Jpeg(const cv::Mat& image) {
  std::vector<uint8_t> buf;
  cv::imencode(".jpg", image, buf, {cv::IMWRITE_JPEG_QUALITY, 90});
  return std::string(buf.begin(), buf.end());
}

struct Data {
  core::MotionModel model;
  core::TrialData trial;
  std::vector<std::string> frames;      // JPEG
  std::vector<std::string> background;  // JPEG
};

inline const Data& TestData() {
  static const Data* d = [] {
    auto* d = new Data;
    d->model = *core::TrainMotionModel(
        {*core::ReadPoseCsv(core::MotionPath(kDataset, "S1", "Walking", 3))});
    d->trial =
        *core::ReadTrial(kDataset, core::TrialId{"S1", "Walking", 1, "C1"});
    const std::vector<cv::Mat> video =
        *core::ReadVideoFrames(d->trial.video_path, 100);
    const std::vector<cv::Mat> background =
        *core::ReadVideoFrames(d->trial.background_path, 20);
    for (const cv::Mat& f : video) d->frames.push_back(Jpeg(f));
    for (const cv::Mat& f : background) d->background.push_back(Jpeg(f));
    return d;
  }();
  return *d;
}

inline v1::CreateSessionRequest Request(const std::string& id,
                                        int particles = 60) {
  const Data& d = TestData();
  v1::CreateSessionRequest r;
  r.set_session_id(id);
  *r.mutable_camera() = wire::ToProto(d.trial.calibration);
  r.set_motion_model("walking");
  r.mutable_tracker()->set_algorithm(v1::ICPF);
  r.mutable_tracker()->set_num_particles(particles);
  r.mutable_tracker()->set_seed(3);
  for (const std::string& b : d.background) r.add_background_jpeg(b);
  const core::Joints& pose = d.trial.ground_truth->poses.front();
  for (int j = 0; j < core::kNumJoints; ++j) {
    v1::Point3* p = r.mutable_initial_pose()->add_joints();
    p->set_x(pose(0, j));
    p->set_y(pose(1, j));
    p->set_z(pose(2, j));
  }
  return r;
}

// The session of Request() run offline, in-process: what the server must
// answer, frame for frame.
inline std::unique_ptr<core::TrackingSession> Offline(int particles = 60) {
  const Data& d = TestData();
  core::SessionConfig c;
  c.camera = d.trial.calibration;
  c.model = d.model;
  c.filter.num_particles = particles;
  c.filter.seed = 3;
  c.initial_pose = d.trial.ground_truth->poses.front();
  core::JpegDecoder decoder(c.jpeg);
  std::vector<cv::Mat> background;
  for (const std::string& b : d.background)
    background.push_back(*decoder.Decode(b, {}, c.evidence.reduction));
  return *core::TrackingSession::Create(c, background);
}

// A server's answer equals the offline tracker's result, bit for bit.
inline void ExpectSame(const v1::PoseEstimate& e, const core::FrameResult& r) {
  ASSERT_FALSE(e.has_error()) << e.error().message();
  ASSERT_EQ(e.frame_index(), r.frame_index);
  ASSERT_EQ(e.pose().joints_size(), core::kNumJoints);
  for (int j = 0; j < core::kNumJoints; ++j) {
    EXPECT_EQ(e.pose().joints(j).x(), r.estimate.joints(0, j));
    EXPECT_EQ(e.pose().joints(j).y(), r.estimate.joints(1, j));
    EXPECT_EQ(e.pose().joints(j).z(), r.estimate.joints(2, j));
  }
}

// Streams frames [from, to) of the test video on session `id` (with
// `authorization` metadata unless empty) and returns the answers.
inline std::vector<v1::PoseEstimate> StreamFrames(
    v1::PoseTracker::Stub& stub, const std::string& id, int from, int to,
    const std::string& authorization = "") {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
  ctx.AddMetadata("x-session-id", id);
  if (!authorization.empty()) ctx.AddMetadata("authorization", authorization);
  auto rw = stub.Track(&ctx);
  std::vector<v1::PoseEstimate> answers;
  for (int f = from; f < to; ++f) {
    v1::Frame frame;
    frame.set_frame_index(f);
    frame.set_jpeg(TestData().frames[f]);
    v1::PoseEstimate e;
    if (!rw->Write(frame) || !rw->Read(&e)) break;
    answers.push_back(e);
  }
  rw->WritesDone();
  const grpc::Status st = rw->Finish();
  EXPECT_TRUE(st.ok()) << st.error_message();
  return answers;
}

// Offline() on frames [0, to): what a session that nothing interrupted
// answers.
inline std::vector<core::FrameResult> UninterruptedResults(int to) {
  auto session = Offline();
  std::vector<core::FrameResult> out;
  for (int f = 0; f < to; ++f)
    out.push_back(*session->ProcessJpeg(f, TestData().frames[f]));
  return out;
}

// A fixture whose tests talk to a server on a free loopback port that serves
// the test model, through an insecure channel.
class LocalServiceTest : public testing::Test {
 protected:
  void StartLocalService(TrackerServer::Options o = {}) {
    o.address = "127.0.0.1:0";
    absl::StatusOr<std::unique_ptr<TrackerServer>> s =
        TrackerServer::Start(o, {{"walking", TestData().model}});
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(*s);
    channel_ =
        grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->port()),
                            grpc::InsecureChannelCredentials());
    stub_ = v1::PoseTracker::NewStub(channel_);
  }

  std::unique_ptr<TrackerServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::PoseTracker::Stub> stub_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_TESTS_SERVICE_TEST_DATA_H_
