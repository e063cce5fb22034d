#include "server/particle_budget.h"

#include <algorithm>
#include <cmath>

namespace posestream::server {

absl::Status ParticleBudget::Options::Validate() const {
  if (!(frame_budget_ms >= 0 && frame_budget_ms <= 60000))
    return absl::InvalidArgumentError(
        "frame_budget_ms must be in 0..60000 (0: off)");
  if (min_particles < 1 || min_particles > 100000)
    return absl::InvalidArgumentError(
        "the budget's min_particles must be in 1..100000");
  if (!(shed_factor > 0 && shed_factor < 1) || !(recover_factor > 1) ||
      !(recover_below > 0 && recover_below <= 1)) {
    return absl::InvalidArgumentError(
        "the budget's shed_factor must be in (0, 1), recover_factor above 1 "
        "and recover_below in (0, 1]");
  }
  return absl::OkStatus();
}

ParticleBudget::ParticleBudget(const Options& options, int max_particles)
    : options_(options),
      max_(std::max(1, max_particles)),
      floor_(std::clamp(options.min_particles, 1, max_)),
      cap_(max_) {}

void ParticleBudget::StartAt(int cap) {
  cap_.store(std::clamp(cap, floor_, max_), std::memory_order_relaxed);
}

int ParticleBudget::AfterFrame(double latency_ms) {
  int cap = cap_.load(std::memory_order_relaxed);
  if (!options_.enabled()) return cap;
  if (latency_ms > options_.frame_budget_ms) {
    // Far behind sheds more at once: by the budget's share of the latency
    // when that is below shed_factor (a backlog at a session's start is
    // several frames deep before its first late answer).
    const double factor =
        std::min(options_.shed_factor, options_.frame_budget_ms / latency_ms);
    cap = std::max(floor_, static_cast<int>(std::floor(cap * factor)));
  } else if (latency_ms < options_.recover_below * options_.frame_budget_ms) {
    // At least one more, so that a small cap still grows.
    cap = std::min(
        max_, std::max(cap + 1, static_cast<int>(
                                    std::ceil(cap * options_.recover_factor))));
  }
  cap_.store(cap, std::memory_order_relaxed);
  return cap;
}

}  // namespace posestream::server
