#ifndef POSESTREAM_SERVER_FRAME_RATE_QUOTA_H_
#define POSESTREAM_SERVER_FRAME_RATE_QUOTA_H_

#include <chrono>
#include <map>
#include <mutex>
#include <string>

#include "absl/status/status.h"

namespace posestream::server {

// Frames per second per identity, as a token bucket: an identity may send
// `burst` frames at once and `frames_per_second` on average, over all its
// streams. Without it one identity's streams could take every worker from
// the others'. The anonymous identity "" (a server without tokens) has no
// quota: there is no one to be fair between.
class FrameRateQuota {
 public:
  struct Options {
    // 0: no quota.
    double frames_per_second = 240;
    // Frames an identity may send at once; 0: one second's worth.
    double burst = 0;
    absl::Status Validate() const;
  };
  using Clock = std::chrono::steady_clock;

  explicit FrameRateQuota(const Options& options);

  // Takes one frame of `identity`'s quota at `now`; false when none is left
  // (the frame is refused and costs nothing).
  bool TryTake(const std::string& identity, Clock::time_point now);
  const Options& options() const { return options_; }

 private:
  struct Bucket {
    double tokens;
    Clock::time_point refilled;
  };
  Options options_;
  double burst_;
  std::mutex mu_;
  // One per identity that has sent a frame: bounded by the token file's
  // identities (TokenAuthenticator::kMaxTokens).
  std::map<std::string, Bucket> buckets_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_FRAME_RATE_QUOTA_H_
