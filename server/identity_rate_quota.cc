#include "server/identity_rate_quota.h"

#include <algorithm>

namespace posestream::server {

absl::Status IdentityRateQuota::Options::Validate() const {
  if (!(per_second >= 0 && per_second <= 1e6))
    return absl::InvalidArgumentError(
        "a rate per identity must be in 0..1000000 per second");
  if (!(burst >= 0 && burst <= 1e6))
    return absl::InvalidArgumentError(
        "a burst per identity must be in 0..1000000");
  return absl::OkStatus();
}

IdentityRateQuota::IdentityRateQuota(const Options& options)
    : options_(options),
      burst_(options.burst > 0 ? options.burst
                               : std::max(1.0, options.per_second)) {}

bool IdentityRateQuota::TryTake(const std::string& identity,
                                Clock::time_point now) {
  if (identity.empty() || options_.per_second <= 0) return true;
  std::lock_guard<std::mutex> lock(mu_);
  auto [it, fresh] = buckets_.try_emplace(identity, Bucket{burst_, now});
  Bucket& b = it->second;
  if (!fresh && now > b.refilled) {
    const double seconds =
        std::chrono::duration<double>(now - b.refilled).count();
    b.tokens = std::min(burst_, b.tokens + seconds * options_.per_second);
    b.refilled = now;
  }
  if (b.tokens < 1) return false;
  b.tokens -= 1;
  return true;
}

}  // namespace posestream::server
