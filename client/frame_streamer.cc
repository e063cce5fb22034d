#include "client/frame_streamer.h"

#include <condition_variable>
#include <mutex>
#include <thread>

#include "absl/strings/str_cat.h"

namespace posestream::client {

namespace {

using Clock = std::chrono::steady_clock;

// One Track call sending frames [result->frames.size(), total) and appending
// their answers to result; the stream's status.
absl::Status StreamOnce(Connection& connection, const std::string& session_id,
                        const JpegFrames& frames, const StreamOptions& options,
                        int total, Clock::time_point start,
                        StreamResult* result) {
  const int video = static_cast<int>(frames.jpeg.size());
  const int64_t span = frames.indices.back() - frames.indices.front() + 1;
  const auto index_of = [&](int i) {
    return frames.indices[i % video] + (i / video) * span;
  };
  const int first = static_cast<int>(result->frames.size());
  grpc::ClientContext ctx;
  connection.Prepare(&ctx, session_id);
  ctx.set_deadline(std::chrono::system_clock::now() + options.deadline);
  auto stream = connection.tracker()->Track(&ctx);
  std::vector<Clock::time_point> sent(total);
  std::mutex mu;
  std::condition_variable cv;
  int answered = first;
  bool reader_done = false;
  std::thread writer([&] {
    for (int i = first; i < total; ++i) {
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] {
          return reader_done || i - answered < std::max(1, options.window);
        });
        if (reader_done) break;
      }
      if (options.rate_fps > 0) {
        std::this_thread::sleep_until(
            start + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(i / options.rate_fps)));
      }
      v1::Frame f;
      f.set_frame_index(index_of(i));
      f.set_timestamp_us(static_cast<int64_t>(1e6 * index_of(i) / frames.fps));
      f.set_jpeg(frames.jpeg[i % video]);
      {
        std::lock_guard<std::mutex> lock(mu);
        sent[i] = Clock::now();
      }
      if (!stream->Write(f)) break;
    }
    stream->WritesDone();
  });
  v1::PoseEstimate estimate;
  while (static_cast<int>(result->frames.size()) < total &&
         stream->Read(&estimate)) {
    const Clock::time_point now = Clock::now();
    FrameOutcome o;
    o.frame_index = estimate.frame_index();
    {
      std::lock_guard<std::mutex> lock(mu);
      o.sent_at = sent[result->frames.size()];
      o.latency_ms =
          std::chrono::duration<double, std::milli>(now - o.sent_at).count();
      ++answered;
    }
    cv.notify_all();
    o.estimate = std::move(estimate);
    result->frames.push_back(std::move(o));
    if (options.progress)
      options.progress(static_cast<int>(result->frames.size()), total);
  }
  {
    std::lock_guard<std::mutex> lock(mu);
    reader_done = true;
  }
  cv.notify_all();
  writer.join();
  const grpc::Status status = stream->Finish();
  if (!status.ok()) {
    return absl::Status(
        static_cast<absl::StatusCode>(status.error_code()),
        absl::StrCat("Track: ", status.error_message(), " (after ",
                     result->frames.size(), " of ", total, " frames)"));
  }
  if (static_cast<int>(result->frames.size()) != total) {
    return absl::DataLossError(absl::StrCat("Track: ", result->frames.size(),
                                            " answers for ", total, " frames"));
  }
  return absl::OkStatus();
}

}  // namespace

StreamResult StreamFrames(Connection& connection, const std::string& session_id,
                          const JpegFrames& frames,
                          const StreamOptions& options) {
  StreamResult result;
  if (frames.jpeg.empty()) {
    result.status = absl::InvalidArgumentError("Track: no frames to send");
    return result;
  }
  const int total = options.total_frames > 0
                        ? options.total_frames
                        : static_cast<int>(frames.jpeg.size());
  const Clock::time_point start = Clock::now();
  auto backoff = std::chrono::milliseconds(100);
  for (;;) {
    result.status = StreamOnce(connection, session_id, frames, options, total,
                               start, &result);
    // UNAVAILABLE: the server drains or its replica went away; the session
    // lives on in a snapshot, so reconnect (the channel picks the next
    // server) and resend from the first unanswered frame. A stream-level
    // INTERNAL never comes from posestream-server (it reports errors per
    // frame): it is a proxy whose upstream died mid-stream (nginx: "upstream
    // prematurely closed"), the same case.
    // FAILED_PRECONDITION: a server from before issue 21 still held the
    // session's previous stream (it let go only after the client had that
    // stream's status, or, after a drop, once it noticed); it lets go by
    // itself, so try again. ABORTED is not retried: another stream of this
    // session took it over (DESIGN §6), and two clients that retried would
    // take the session from each other in turn.
    const absl::StatusCode code = result.status.code();
    if ((code != absl::StatusCode::kUnavailable &&
         code != absl::StatusCode::kInternal &&
         code != absl::StatusCode::kFailedPrecondition) ||
        result.reconnects >= options.max_reconnects)
      break;
    ++result.reconnects;
    std::this_thread::sleep_for(backoff);
    backoff = std::min(2 * backoff, std::chrono::milliseconds(2000));
    // Wait for a server to take connections again (the next replica, or this
    // one restarted), instead of failing fast while the channel is down.
    connection.channel()->WaitForConnected(std::chrono::system_clock::now() +
                                           options.reconnect_wait);
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace posestream::client
