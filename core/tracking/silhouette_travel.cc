#include "core/tracking/silhouette_travel.h"

#include <algorithm>
#include <cmath>

namespace posestream::core {

void SilhouetteTravel::Observe(int frames_elapsed,
                               const std::optional<Eigen::Vector2d>& floor_mm) {
  if (options_.window_frames <= 0) return;
  state_.clock += std::max(1, frames_elapsed);
  std::vector<Point>& points = state_.points;
  if (floor_mm && floor_mm->allFinite()) {
    if (!points.empty()) {
      const Point& last = points.back();
      const double per_frame = (*floor_mm - last.floor_mm).norm() /
                               static_cast<double>(state_.clock - last.frame);
      if (per_frame > options_.max_jump_mm_per_frame) points.clear();
    }
    points.push_back({state_.clock, *floor_mm});
  }
  const int64_t oldest = state_.clock - options_.window_frames + 1;
  points.erase(points.begin(),
               std::find_if(points.begin(), points.end(),
                            [&](const Point& p) { return p.frame >= oldest; }));
  Fit();
}

void SilhouetteTravel::Restore(const State& state) {
  // A clock far beyond any stream's length (2^50 frames is millennia at 60
  // Hz) would only overflow later.
  constexpr int64_t kMaxClock = int64_t{1} << 50;
  state_ = State{std::clamp<int64_t>(state.clock, 0, kMaxClock), {}};
  const int64_t oldest = state_.clock - options_.window_frames + 1;
  for (const Point& p : state.points) {
    const bool in_order =
        state_.points.empty() || p.frame > state_.points.back().frame;
    if (p.frame >= oldest && p.frame <= state_.clock && in_order &&
        p.floor_mm.allFinite())
      state_.points.push_back(p);
  }
  Fit();
}

void SilhouetteTravel::Fit() {
  velocity_.reset();
  const std::vector<Point>& points = state_.points;
  const int n = static_cast<int>(points.size());
  if (n < std::max(2, options_.min_points)) return;
  double mean_t = 0;
  Eigen::Vector2d mean_p = Eigen::Vector2d::Zero();
  for (const Point& p : points) {
    mean_t += static_cast<double>(p.frame);
    mean_p += p.floor_mm;
  }
  mean_t /= n;
  mean_p /= n;
  double tt = 0;
  Eigen::Vector2d tp = Eigen::Vector2d::Zero();
  for (const Point& p : points) {
    const double dt = static_cast<double>(p.frame) - mean_t;
    tt += dt * dt;
    tp += dt * (p.floor_mm - mean_p);
  }
  if (!(tt > 0)) return;
  const Eigen::Vector2d v = tp / tt;
  if (v.norm() >= options_.min_speed_mm_per_frame) velocity_ = v;
}

}  // namespace posestream::core
