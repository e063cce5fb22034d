#ifndef POSESTREAM_CORE_TRACKING_SILHOUETTE_TRAVEL_H_
#define POSESTREAM_CORE_TRACKING_SILHOUETTE_TRAVEL_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace posestream::core {

// The walker's direction of travel on the floor as the image shows it: a
// least-squares line through the silhouette's foot point on the floor over
// the last frames. It knows nothing of the filter, so a track that went
// wrong cannot drag it along. On the hard suite it points within 18 degrees
// of the truth's heading at the median and more than 60 degrees off in about
// 5 % of the frames, where the filter's own heading was more than 60 degrees
// off in 12-19 % (docs/TRACKER.md, session 17): a weak cue, but one that does
// not fail with the track.
class SilhouetteTravel {
 public:
  struct Options {
    int window_frames = 20;  // the fit's span (frames); 0 turns it off
    // Points the fit needs within the window (a cut or a hidden foot leaves
    // fewer).
    int min_points = 8;
    // A step further than this (mm per frame) is a cut or a different
    // person: the points before it are forgotten.
    double max_jump_mm_per_frame = 120;
    // Below this speed (mm per frame) the direction is noise: a walker covers
    // about 20.
    double min_speed_mm_per_frame = 8;
  };
  // One foot point; `frame` on the clock that Observe advances.
  struct Point {
    int64_t frame = 0;
    Eigen::Vector2d floor_mm = Eigen::Vector2d::Zero();  // world x, y
  };
  // What a snapshot keeps.
  struct State {
    int64_t clock = 0;          // frames observed, gaps included
    std::vector<Point> points;  // those in the window, oldest first
  };

  SilhouetteTravel() = default;
  explicit SilhouetteTravel(const Options& options) : options_(options) {}

  // The next frame, `frames_elapsed` (at least 1) after the last one, and its
  // silhouette's foot point on the floor (world mm) when it shows one.
  void Observe(int frames_elapsed,
               const std::optional<Eigen::Vector2d>& floor_mm);
  // The fitted floor velocity (world mm per frame), when the window holds
  // enough points and they move fast enough.
  std::optional<Eigen::Vector2d> Velocity() const { return velocity_; }

  const State& state() const { return state_; }
  // Continues from a saved state. Points outside this window, out of order
  // or not finite are dropped, so a hostile snapshot cannot grow it.
  void Restore(const State& state);

 private:
  void Fit();
  Options options_;
  State state_;
  std::optional<Eigen::Vector2d> velocity_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_SILHOUETTE_TRAVEL_H_
