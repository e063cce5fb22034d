#include "client/frame_streamer.h"

#include <condition_variable>
#include <mutex>
#include <thread>

#include "absl/strings/str_cat.h"

namespace posestream::client {

absl::StatusOr<StreamResult> StreamFrames(Connection& connection,
                                          const std::string& session_id,
                                          const JpegFrames& frames,
                                          const StreamOptions& options) {
  using Clock = std::chrono::steady_clock;
  const int total = static_cast<int>(frames.jpeg.size());
  grpc::ClientContext ctx;
  connection.Prepare(&ctx, session_id);
  ctx.set_deadline(std::chrono::system_clock::now() + options.deadline);
  auto stream = connection.tracker()->Track(&ctx);
  std::vector<Clock::time_point> sent(total);
  std::mutex mu;
  std::condition_variable cv;
  int answered = 0;
  bool reader_done = false;
  const Clock::time_point start = Clock::now();
  std::thread writer([&] {
    for (int i = 0; i < total; ++i) {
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
      f.set_frame_index(frames.indices[i]);
      f.set_timestamp_us(
          static_cast<int64_t>(1e6 * frames.indices[i] / frames.fps));
      f.set_jpeg(frames.jpeg[i]);
      {
        std::lock_guard<std::mutex> lock(mu);
        sent[i] = Clock::now();
      }
      if (!stream->Write(f)) break;
    }
    stream->WritesDone();
  });
  StreamResult result;
  v1::PoseEstimate estimate;
  while (static_cast<int>(result.frames.size()) < total &&
         stream->Read(&estimate)) {
    const Clock::time_point now = Clock::now();
    FrameOutcome o;
    o.frame_index = estimate.frame_index();
    {
      std::lock_guard<std::mutex> lock(mu);
      o.latency_ms = std::chrono::duration<double, std::milli>(
                         now - sent[result.frames.size()])
                         .count();
      ++answered;
    }
    cv.notify_all();
    o.estimate = std::move(estimate);
    result.frames.push_back(std::move(o));
    if (options.progress)
      options.progress(static_cast<int>(result.frames.size()), total);
  }
  {
    std::lock_guard<std::mutex> lock(mu);
    reader_done = true;
  }
  cv.notify_all();
  writer.join();
  const grpc::Status status = stream->Finish();
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!status.ok()) {
    return absl::Status(
        static_cast<absl::StatusCode>(status.error_code()),
        absl::StrCat("Track: ", status.error_message(), " (after ",
                     result.frames.size(), " of ", total, " frames)"));
  }
  if (static_cast<int>(result.frames.size()) != total) {
    return absl::DataLossError(absl::StrCat("Track: ", result.frames.size(),
                                            " answers for ", total, " frames"));
  }
  return result;
}

}  // namespace posestream::client
