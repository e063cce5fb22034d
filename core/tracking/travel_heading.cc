#include "core/tracking/travel_heading.h"

#include <algorithm>
#include <cmath>

namespace posestream::core {
namespace {
// Half a second at HumanEva's 60 frames/s: a whole step, so the pelvis's
// sideways sway within it averages out.
constexpr int kTravelWindow = 15;
}  // namespace

void LearnTravelHeading(const std::vector<std::vector<int>>& runs,
                        const std::vector<PoseState>& states, Dynamics* dyn) {
  double c = 0, s = 0;
  int n = 0;
  const double min_distance = 0.5 * dyn->speed * 2 * kTravelWindow;
  for (const auto& run : runs) {
    for (std::size_t k = kTravelWindow; k + kTravelWindow < run.size(); ++k) {
      const Eigen::Vector2d step = (states[run[k + kTravelWindow]].root -
                                    states[run[k - kTravelWindow]].root)
                                       .head<2>();
      if (!(step.norm() > min_distance)) continue;
      const double offset = WrapAngle(std::atan2(step.y(), step.x()) -
                                      states[run[k]].orientation.z());
      c += std::cos(offset);
      s += std::sin(offset);
      ++n;
    }
  }
  dyn->travel_heading_offset = 0;
  dyn->travel_heading_agreement = 0;
  if (n == 0) return;
  dyn->travel_heading_offset = std::atan2(s, c);
  dyn->travel_heading_agreement = std::min(1.0, std::hypot(c, s) / n);
}

double TurnTowardTravel(double heading, const Eigen::Vector2d& velocity,
                        const Dynamics& dyn, const TravelPull& pull) {
  const double gain = pull.gain;
  if (!(gain > 0) || dyn.travel_heading_agreement < pull.min_agreement)
    return 0;
  const double speed = velocity.norm();
  if (!(speed > 0) || !(dyn.speed > 0)) return 0;
  const double facing =
      std::atan2(velocity.y(), velocity.x()) - dyn.travel_heading_offset;
  const double off = WrapAngle(facing - heading);
  const double beyond = std::max(0.0, std::abs(off) - pull.dead_zone_rad);
  return gain * std::min(1.0, speed / dyn.speed) * std::copysign(beyond, off);
}

}  // namespace posestream::core
