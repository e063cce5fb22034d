#include "core/tracking/track_quality.h"

#include <algorithm>
#include <cmath>

namespace posestream::core {

const char* TrackStateName(TrackState state) {
  switch (state) {
    case TrackState::kTracking:
      return "tracking";
    case TrackState::kLost:
      return "lost";
    case TrackState::kReacquiring:
      return "reacquiring";
  }
  return "?";
}

absl::Status TrackMonitor::Options::Validate() const {
  if (!(lost_below >= 0 && lost_below <= good_above && good_above <= 1)) {
    return absl::InvalidArgumentError(
        "track monitor thresholds need 0 <= lost_below <= good_above <= 1");
  }
  if (frames_to_lose < 1 || frames_to_lose > 1000 || frames_to_trust < 1 ||
      frames_to_trust > 1000) {
    return absl::InvalidArgumentError(
        "frames_to_lose and frames_to_trust must be in 1..1000");
  }
  return absl::OkStatus();
}

TrackQuality TrackMonitor::Update(bool has_person, double model_on_silhouette,
                                  double silhouette_covered,
                                  double head_foot_agreement,
                                  bool criteria_fallback,
                                  double depth_agreement) {
  TrackQuality q;
  if (has_person) {
    q.overlap = std::sqrt(std::clamp(model_on_silhouette, 0.0, 1.0) *
                          std::clamp(silhouette_covered, 0.0, 1.0));
    q.head_foot_agreement = std::clamp(head_foot_agreement, 0.0, 1.0);
    q.depth_agreement = std::clamp(depth_agreement, 0.0, 1.0);
    q.confidence = q.overlap * q.head_foot_agreement * q.depth_agreement;
    // No pose the model can express passed the image's criteria: the
    // estimate is a guess even where it overlaps.
    if (criteria_fallback) q.confidence *= 0.5;
  }
  const bool bad = q.confidence < options_.lost_below;
  const bool good = q.confidence >= options_.good_above;
  state_.bad_streak = bad ? state_.bad_streak + 1 : 0;
  state_.good_streak = good ? state_.good_streak + 1 : 0;
  switch (state_.state) {
    case TrackState::kTracking:
      if (state_.bad_streak >= options_.frames_to_lose)
        state_.state = TrackState::kLost;
      break;
    case TrackState::kLost:
      if (good) state_.state = TrackState::kReacquiring;
      break;
    case TrackState::kReacquiring:
      if (bad) {
        state_.state = TrackState::kLost;
      } else if (state_.good_streak >= options_.frames_to_trust) {
        state_.state = TrackState::kTracking;
        ++state_.reacquisitions;
        q.reacquired = true;
      }
      break;
  }
  if (state_.state == TrackState::kLost) ++state_.frames_lost;
  q.state = state_.state;
  return q;
}

}  // namespace posestream::core
