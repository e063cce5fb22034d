#ifndef POSESTREAM_SERVER_IDENTITY_RATE_QUOTA_H_
#define POSESTREAM_SERVER_IDENTITY_RATE_QUOTA_H_

#include <chrono>
#include <map>
#include <mutex>
#include <string>

#include "absl/status/status.h"

namespace posestream::server {

// A rate per identity, as a token bucket: an identity may take `burst` at
// once and `per_second` on average, over all its calls. The server keeps one
// for frames (without it one identity's streams could take every worker from
// the others') and one for session creations (each decodes a session's
// background JPEGs on the one creation thread). The anonymous identity "" (a
// server without tokens) has no quota: there is no one to be fair between.
class IdentityRateQuota {
 public:
  struct Options {
    // Takes per second (frames, creations); 0: no quota.
    double per_second = 240;
    // Takes an identity may make at once; 0: one second's worth (at least 1).
    double burst = 0;
    absl::Status Validate() const;
  };
  using Clock = std::chrono::steady_clock;

  explicit IdentityRateQuota(const Options& options);

  // Takes one from `identity`'s quota at `now`; false when none is left
  // (the call or frame is refused and costs nothing).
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
  // One per identity that has taken: bounded by the token file's identities
  // (TokenAuthenticator::kMaxTokens).
  std::map<std::string, Bucket> buckets_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_IDENTITY_RATE_QUOTA_H_
