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
  // Frames to send; more than the video repeats it with indices that keep
  // increasing (long load tests). 0: the video once.
  int total_frames = 0;
  // Times a stream that ended UNAVAILABLE, INTERNAL (a proxy's) or
  // FAILED_PRECONDITION (an older server's busy session) is reopened, with
  // backoff from 0.1 to 2 s, going on from the first unanswered frame.
  int max_reconnects = 10;
  std::chrono::seconds reconnect_wait{5};  // per reconnect, for a server
  std::function<void(int done, int total)>
      progress;  // optional, called per answer
};

struct FrameOutcome {
  int64_t frame_index = 0;
  v1::PoseEstimate estimate;  // estimate.has_error() for a refused frame
  double latency_ms = 0;      // from sending the frame to reading its answer
  std::chrono::steady_clock::time_point sent_at;  // when it was sent
};

struct StreamResult {
  std::vector<FrameOutcome> frames;  // answers in order, also when it failed
  double seconds = 0;                // wall time of the whole stream
  int reconnects = 0;                // streams reopened (see max_reconnects)
  absl::Status status;  // the last stream's: OK when every frame was answered
};

// Streams frames to a session (metadata x-session-id) and collects one
// answer per frame, reconnecting when that can help (see max_reconnects).
StreamResult StreamFrames(Connection& connection, const std::string& session_id,
                          const JpegFrames& frames,
                          const StreamOptions& options);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_FRAME_STREAMER_H_
