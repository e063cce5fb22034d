#ifndef POSESTREAM_CLIENT_FRAME_STREAMER_H_
#define POSESTREAM_CLIENT_FRAME_STREAMER_H_

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/connection.h"
#include "client/jpeg_frames.h"
#include "posestream/v1/tracker.grpc.pb.h"

namespace posestream::client {

struct StreamOptions {
  double rate_fps = 0;  // 0: as fast as the server answers
  int window = 4;       // frames sent and not yet answered, at most
  std::chrono::seconds deadline{3600};
  std::function<void(int done, int total)>
      progress;  // optional, called per answer
};

struct FrameOutcome {
  int64_t frame_index = 0;
  v1::PoseEstimate estimate;  // estimate.has_error() for a refused frame
  double latency_ms = 0;      // from sending the frame to reading its answer
};

struct StreamResult {
  std::vector<FrameOutcome> frames;
  double seconds = 0;  // wall time of the whole stream
};

// Streams frames to a session on one Track call (metadata x-session-id) and
// collects one answer per frame. A stream-level failure is returned as the
// error.
absl::StatusOr<StreamResult> StreamFrames(Connection& connection,
                                          const std::string& session_id,
                                          const JpegFrames& frames,
                                          const StreamOptions& options);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_FRAME_STREAMER_H_
