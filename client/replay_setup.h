#ifndef POSESTREAM_CLIENT_REPLAY_SETUP_H_
#define POSESTREAM_CLIENT_REPLAY_SETUP_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "client/connection.h"
#include "client/jpeg_frames.h"
#include "client/replay_command.h"
#include "core/formats/humaneva.h"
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

// CreateSession with a deadline; the session's id.
absl::StatusOr<std::string> CreateRemoteSession(
    Connection& connection, const v1::CreateSessionRequest& request);
absl::Status CloseRemoteSession(Connection& connection, const std::string& id);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_REPLAY_SETUP_H_
