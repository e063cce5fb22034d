// The wire names are binding (DESIGN §6): outside clients are written against
// them.
#include <gtest/gtest.h>

#include "posestream/v1/tracker.grpc.pb.h"
#include "posestream/v1/tracker.pb.h"

namespace posestream {
namespace {

TEST(ProtoTest, ServiceHasTheDesignedMethods) {
  const google::protobuf::ServiceDescriptor* service =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(
          v1::PoseTracker::service_full_name());
  ASSERT_NE(service, nullptr);
  EXPECT_EQ(service->full_name(), "posestream.v1.PoseTracker");
  for (const char* name : {"CreateSession", "Track", "GetSession",
                           "CloseSession", "ListMotionModels"}) {
    EXPECT_NE(service->FindMethodByName(name), nullptr) << name;
  }
  const auto* track = service->FindMethodByName("Track");
  EXPECT_TRUE(track->client_streaming());
  EXPECT_TRUE(track->server_streaming());
}

TEST(ProtoTest, MessagesHaveTheDesignedFields) {
  const std::map<const google::protobuf::Descriptor*, std::vector<const char*>>
      expected = {
          {v1::Calibration::descriptor(),
           {"fx", "fy", "cx", "cy", "skew", "distortion", "rotation",
            "translation", "width", "height"}},
          {v1::Pose::descriptor(),
           {"joints", "root", "orientation", "coefficients"}},
          {v1::TrackerConfig::descriptor(),
           {"algorithm", "num_particles", "seed", "limb_constraint",
            "joint_constraint"}},
          {v1::CreateSessionRequest::descriptor(),
           {"session_id", "camera", "motion_model", "tracker",
            "background_jpeg", "initial_pose"}},
          {v1::Frame::descriptor(), {"frame_index", "timestamp_us", "jpeg"}},
          {v1::FrameStats::descriptor(),
           {"particles_evaluated", "particles_pruned", "extra_rounds",
            "effective_sample_size", "decode_us", "evidence_us", "filter_us",
            "total_us"}},
          {v1::FrameError::descriptor(), {"code", "message"}},
          {v1::PoseEstimate::descriptor(),
           {"frame_index", "pose", "joints_2d", "stats", "error"}},
          {v1::Session::descriptor(),
           {"session_id", "algorithm", "frames_processed", "frames_failed",
            "last_frame_index"}},
      };
  for (const auto& [descriptor, fields] : expected) {
    for (const char* field : fields) {
      EXPECT_NE(descriptor->FindFieldByName(field), nullptr)
          << descriptor->full_name() << "." << field;
    }
  }
  const auto* algorithm = v1::Algorithm_descriptor();
  for (const char* value :
       {"ALGORITHM_UNSPECIFIED", "ICPF", "CONDENSATION", "APSOPF"}) {
    EXPECT_NE(algorithm->FindValueByName(value), nullptr) << value;
  }
}

TEST(ProtoTest, FrameRoundTripsThroughTheWire) {
  v1::Frame frame;
  frame.set_frame_index(42);
  frame.set_timestamp_us(700000);
  frame.set_jpeg(std::string("\xff\xd8\xff", 3));
  v1::Frame back;
  ASSERT_TRUE(back.ParseFromString(frame.SerializeAsString()));
  EXPECT_EQ(back.frame_index(), 42);
  EXPECT_EQ(back.jpeg().size(), 3u);
}

}  // namespace
}  // namespace posestream
