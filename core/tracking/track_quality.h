#ifndef POSESTREAM_CORE_TRACKING_TRACK_QUALITY_H_
#define POSESTREAM_CORE_TRACKING_TRACK_QUALITY_H_

#include <cstdint>

#include "absl/status/status.h"

namespace posestream::core {

// Whether the answers can be trusted, judged from the image alone (no ground
// truth): a live client needs to know when the tracker has lost the person.
enum class TrackState {
  kTracking = 0,     // the estimate explains the silhouette
  kLost = 1,         // it has not for a while; the filter is re-seeded from
                     // the silhouette every frame
  kReacquiring = 2,  // it explains the silhouette again, not yet for long
};
const char* TrackStateName(TrackState state);  // tracking|lost|reacquiring

// One frame's verdict.
struct TrackQuality {
  // In [0, 1]: sqrt(model_on_silhouette * silhouette_covered) of the
  // estimate's rendered body, times its head-and-foot agreement with the
  // silhouette's box, times its depth's agreement with the silhouette's foot
  // point, halved when the criteria fell back (too few candidates passed);
  // 0 when the frame has no silhouette.
  double confidence = 0;
  // Its factors, each in [0, 1] (0 when the frame has no silhouette), for
  // researchers who weigh them otherwise: the overlap sqrt(model on
  // silhouette x silhouette covered), the head-and-foot agreement and the
  // depth agreement.
  double overlap = 0, head_foot_agreement = 0, depth_agreement = 0;
  TrackState state = TrackState::kTracking;
  bool reacquired = false;  // this frame ended a loss (REACQUIRING -> TRACKING)
};

// What the monitor carries from frame to frame (kept in session snapshots).
struct TrackMonitorState {
  TrackState state = TrackState::kTracking;
  int bad_streak = 0;   // consecutive frames under Options::lost_below
  int good_streak = 0;  // consecutive frames at or above Options::good_above
  int64_t reacquisitions = 0;
  int64_t frames_lost = 0;  // frames answered in state LOST
};

// A state machine with hysteresis over the per-frame confidence: a few bad
// frames in a row lose the track; a run of good ones is needed to trust it
// again, so that one lucky frame is not reported as a recovery.
class TrackMonitor {
 public:
  // The defaults are the slow hysteresis that the filter's recovery follows
  // (SessionConfig::recovery_monitor); the answers' verdict is Verdict().
  struct Options {
    double lost_below = 0.45;  // a frame under this confidence is bad
    double good_above = 0.6;   // a frame at or above it is good
    int frames_to_lose = 4;    // bad frames in a row: TRACKING -> LOST
    int frames_to_trust = 8;   // good frames in a row: REACQUIRING -> TRACKING
    absl::Status Validate() const;

    // The answers' verdict (SessionConfig::monitor): one frame under 0.75 is
    // not trusted, two at 0.8 or more in a row are again. On the tuning
    // seed's hard events it flags 84 % of the frames above 300 mm (the
    // defaults: 62 %) and answers TRACKING in 85 % of those under 100 mm
    // (78 %); on the standard walk 98 % (docs/TRACKER.md, session 16).
    static constexpr Options Verdict() {
      return {.lost_below = 0.75,
              .good_above = 0.8,
              .frames_to_lose = 1,
              .frames_to_trust = 2};
    }
  };

  explicit TrackMonitor(const Options& options) : options_(options) {}

  // `model_on_silhouette` and `silhouette_covered` as in LikelihoodTerms, of
  // the frame's estimate, `head_foot_agreement` as
  // Likelihood::HeadAndFootAgreement; `has_person`: the frame has a
  // silhouette; `criteria_fallback`: too few candidates passed the criteria;
  // `depth_agreement` as Likelihood::FootPointAgreement.
  TrackQuality Update(bool has_person, double model_on_silhouette,
                      double silhouette_covered, double head_foot_agreement,
                      bool criteria_fallback, double depth_agreement = 1);

  const TrackMonitorState& state() const { return state_; }
  void Restore(const TrackMonitorState& state) { state_ = state; }
  const Options& options() const { return options_; }

 private:
  Options options_;
  TrackMonitorState state_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_TRACK_QUALITY_H_
