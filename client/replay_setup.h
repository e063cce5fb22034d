#ifndef POSESTREAM_CLIENT_REPLAY_SETUP_H_
#define POSESTREAM_CLIENT_REPLAY_SETUP_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "client/jpeg_frames.h"
#include "client/replay_command.h"
#include "core/humaneva.h"
#include "posestream/v1/tracker.grpc.pb.h"

namespace posestream::client {

// A video of the dataset made ready to stream: its JPEG frames and the
// CreateSessionRequest (camera from the .cal, background from the background
// video, initial pose from the ground truth when asked).
struct PreparedReplay {
  core::TrialData trial;
  JpegFrames frames;
  v1::CreateSessionRequest request;
};

absl::StatusOr<PreparedReplay> PrepareReplay(const ReplaySource& source);

std::unique_ptr<v1::PoseTracker::Stub> ConnectTo(const std::string& server,
                                                 int max_message_bytes = 64
                                                                         << 20);
// CreateSession with a deadline; the session's id.
absl::StatusOr<std::string> CreateRemoteSession(
    v1::PoseTracker::Stub* stub, const v1::CreateSessionRequest& request);
absl::Status CloseRemoteSession(v1::PoseTracker::Stub* stub,
                                const std::string& id);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_REPLAY_SETUP_H_
