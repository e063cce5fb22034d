#ifndef POSESTREAM_CORE_TRACKING_TRACKING_SESSION_H_
#define POSESTREAM_CORE_TRACKING_TRACKING_SESSION_H_

#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/concurrency/side_task.h"
#include "core/evidence/image_evidence.h"
#include "core/formats/jpeg_decoder.h"
#include "core/geometry/camera.h"
#include "core/tracking/fixed_lag_smoother.h"
#include "core/tracking/motion_model.h"
#include "core/tracking/particle_filter.h"
#include "core/tracking/track_quality.h"

namespace posestream::core {

// Everything one tracked video needs. The offline `posestream track` and a
// server session run the same object, so that they give the same answers.
struct SessionConfig {
  Calibration camera;
  MotionModel model;
  ParticleFilter::Options filter;
  EvidenceExtractor::Options evidence;
  JpegDecoder::Options jpeg;
  std::optional<Joints>
      initial_pose;  // world mm; without it, auto-initialisation
  // The answers' verdict (FrameResult::quality).
  TrackMonitor::Options monitor = TrackMonitor::Options::Verdict();
  // When the filter acts on a loss: it re-seeds from the silhouette while
  // this monitor is LOST, and the TRACKING-only rules below
  // (min_survivors_while_tracking, particles_while_tracking) follow it. Its
  // hysteresis is slower than the verdict's: re-seeding on thresholds like
  // the verdict's (0.75 / 0.85, 1 / 2 frames) recovered 18 of the tuning
  // seed's 24 hard events within 30 frames instead of 23.
  TrackMonitor::Options recovery_monitor;
  // The share of the particles re-seeded from the silhouette in every frame
  // the recovery monitor is LOST (sensor resetting; 0 turns re-acquisition
  // off).
  double reseed_fraction = 0.3;
  // While the recovery monitor is TRACKING, ICPF re-draws only until this share
  // of the particles passes the criteria (the lower of this and
  // filter.min_survivors_fraction; the latter otherwise): each survivor not
  // bought is an evaluation saved. At 0.5 the filter step is about 25 % cheaper
  // than at 0.8 and ICPF's step 27 % cheaper than CONDENSATION's; the tuning
  // seed's standard walk +0.7 / +0.8 / +0.9 mm (C1 / C2 / C3, 12 tracker
  // seeds), its hard events 63 -> 65 and 65 -> 66 of 72 within 30 frames
  // (dataset seeds 1 and 3, tracker seeds 1-9). Session 12 had kept 0.8 on
  // 3 tracker seeds' events (docs/TRACKER.md, sessions 12 and 19).
  double min_survivors_while_tracking = 0.5;
  // While the recovery monitor is TRACKING, at most this many particles; while
  // LOST or REACQUIRING, all of filter.num_particles: the search widens when
  // the track is in doubt, as KLD-sampling would want, and costs nothing
  // extra while it is sure. 0 (the default) runs the same count in every
  // state. 500 with 1000 particles, on the tuning seed's hard events (48
  // runs): joint error 152.3 -> 150.4 mm, auto-initialised +10 % -> +2 % over
  // ground-truth starts, 42 -> 43 of 48 events recovered; on dataset seed 3
  // 161.6 -> 155.0 mm, +11 % -> +7 %, but 42 -> 40 recovered (docs/TRACKER.md,
  // session 14). The cap follows the state before each frame; the filter's
  // count follows its cap one step later. `posestream track` only (not in
  // the service's TrackerConfig).
  int particles_while_tracking = 0;
  // Fixed-lag smoothing (FixedLagSmoother): frame t is answered once frame
  // t + smoothing_lag has been tracked, from the particles of t weighed by
  // what came after. 0 (the default, for live streams) answers at once. The
  // filter itself runs the same either way.
  int smoothing_lag = 0;  // tracked frames, 0..FixedLagSmoother::kMaxLag
  FixedLagSmoother::Method smoothing_method =
      FixedLagSmoother::Method::kAncestry;
  // With a lag, the answer's joints are a centred average: the pelvis-relative
  // smoothed poses of the consecutive frames up to smoothing_lag either side
  // of it (the later ones given every frame tracked so far, the earlier ones
  // as they were answered), about its own smoothed pelvis. The window is as
  // wide on both sides, so it adds no delay of its own. The weights alone
  // take 3 % off the tuning seed's standard-walk joint error at lag 5, the
  // average 11 % (docs/TRACKER.md, session 13). false: the frame's own
  // smoothed pose.
  bool smoothing_average = true;
  // The most motion steps predicted between two tracked frames: a gap in the
  // frame indices (dropped frames, a client's jump) longer than this is
  // predicted as this many steps. A step costs every candidate one
  // prediction, re-draws included: an ICPF step of 500 particles took 2.3 ms
  // after one frame, 15 ms after 30, 43 ms after 120 and 3.4 s after 10,000
  // (BM_FilterStepAfterGap), so the old bound of 100,000 let one frame hold
  // a worker for about 35 s. 30 is half a second at HumanEva's 60 Hz; a
  // walker predicted further ahead is about as lost, and the monitor's
  // re-acquisition finds them.
  static constexpr int kMaxPredictionSteps = 100000;
  int max_prediction_steps = 30;  // 1..kMaxPredictionSteps
};

struct FrameResult {
  int64_t frame_index = 0;
  Estimate estimate;
  Joints2d joints_2d = Joints2d::Zero();  // the estimate projected, px
  // The frame's own verdict (of the filtered estimate, the one that decides on
  // re-seeding); a smoothed answer keeps it.
  TrackQuality quality;
  // How many tracked frames after this one the answer waited for and used:
  // 0 filtered, SessionConfig::smoothing_lag when smoothed (fewer for the
  // last frames of a video, answered by FlushSmoothed).
  int lag_frames = 0;
  // The effective sample size of the weights the answer was made with: the
  // filter's own (as estimate.effective_sample_size) when lag_frames is 0,
  // else the smoothed weights' (few particles carry a smoothed answer).
  double answer_effective_sample_size = 0;
  int64_t decode_us = 0, evidence_us = 0, filter_us = 0, total_us = 0;
};

// What a session has learned from its frames (the rest follows from its
// SessionConfig and background): enough to continue where it stopped.
struct SessionState {
  FilterState filter;
  int64_t frames_processed = 0, frames_failed = 0, last_frame_index = -1;
  cv::Rect last_silhouette;  // px; where the next frame's person is looked for
  int person_height_px = 0;  // px; ImageEvidence::person_height_px
  TrackMonitorState monitor;           // the answers' verdict
  TrackMonitorState recovery_monitor;  // SessionConfig::recovery_monitor's
};

class TrackingSession {
 public:
  // `background` are BGR frames of the empty scene, each of the camera's size
  // (then reduced by ReduceFrame) or already on the evidence grid (the
  // camera's size / config.evidence.reduction), such as JPEGs decoded
  // reduced, as the server and `posestream track` decode them.
  static absl::StatusOr<std::unique_ptr<TrackingSession>> Create(
      const SessionConfig& config, const std::vector<cv::Mat>& background);
  // The same with the background already learned on the evidence grid (with
  // config.evidence.GridBackground()), for a caller that feeds a
  // BackgroundModel::Builder frame by frame.
  static absl::StatusOr<std::unique_ptr<TrackingSession>> Create(
      const SessionConfig& config, std::unique_ptr<BackgroundModel> background);

  // One frame. Frame indices must increase; a gap of k frames is k prediction
  // steps. A refused frame (bad index, not a JPEG of the session's size,
  // corrupt) returns an error and leaves the filter exactly as it was.
  // `next_jpeg`, when given, is the frame the caller will send next: its
  // decode and evidence then run on a side thread during this frame's filter
  // step, and the next call with the same bytes uses them. The answers are the
  // same with or without it; only the time changes.
  absl::StatusOr<FrameResult> ProcessJpeg(int64_t frame_index,
                                          std::string_view jpeg,
                                          std::string_view next_jpeg = {});

  // With SessionConfig::smoothing_lag K > 0, ProcessJpeg's answer is the
  // filtered one (kept for its stats and verdict), and each tracked frame's
  // answer is also held until K more frames have been tracked. TakeSmoothed
  // returns the held answers that are final now (at most one per tracked
  // frame), oldest first; call it after every ProcessJpeg. FlushSmoothed, at
  // the end of a video, answers every frame still held, each smoothed over
  // the frames seen after it. With K = 0 both return nothing.
  std::vector<FrameResult> TakeSmoothed();
  std::vector<FrameResult> FlushSmoothed();
  int smoothing_lag() const { return config_.smoothing_lag; }

  // Threads (at most SessionConfig::filter.threads) the next frames use.
  void SetActiveThreads(int threads) { filter_->SetActiveThreads(threads); }
  // At most this many particles in the next frames (ParticleFilter's cap;
  // with particles_while_tracking, the lower of the two while TRACKING).
  void SetParticleCap(int particles) { particle_cap_ = particles; }
  SessionState ExportState() const;
  // Continues from an exported state of a session made with the same config
  // and background.
  absl::Status RestoreState(const SessionState& state);
  int64_t frames_processed() const { return frames_processed_; }
  int64_t frames_failed() const { return frames_failed_; }
  int64_t last_frame_index() const { return last_frame_index_; }
  const Camera& camera() const { return camera_; }
  const ParticleFilter& filter() const { return *filter_; }
  const EvidenceExtractor& extractor() const { return *extractor_; }
  // The evidence of the last tracked frame (for checks such as "does the truth
  // pass the criteria"); empty before the first.
  const ImageEvidence& last_evidence() const { return last_evidence_; }
  // The answers' verdict (its reacquisitions and frames_lost are what
  // clients are told), and the state the filter's recovery follows.
  const TrackMonitorState& monitor_state() const { return monitor_.state(); }
  const TrackMonitorState& recovery_state() const {
    return recovery_monitor_.state();
  }

 private:
  TrackingSession(const SessionConfig& config, const Camera& camera,
                  std::unique_ptr<EvidenceExtractor> extractor,
                  std::unique_ptr<ParticleFilter> filter);
  absl::Status CheckIndex(int64_t frame_index) const;
  // A frame's evidence (or why it has none) and what it cost.
  struct PreparedFrame {
    absl::StatusOr<ImageEvidence> evidence =
        absl::FailedPreconditionError("not prepared");
    int64_t decode_us = 0, evidence_us = 0;
  };
  // The evidence depends only on the bytes, the box searched near and the
  // person's height.
  PreparedFrame Prepare(const JpegDecoder& decoder, std::string_view jpeg,
                        const cv::Rect& near, int person_height_px) const;
  absl::StatusOr<FrameResult> Track(int64_t frame_index, ImageEvidence evidence,
                                    const PreparedFrame& costs,
                                    int64_t start_ns);
  // Records the step just taken and moves the answers that are final now to
  // smoothed_.
  void Smooth(const FrameResult& live);
  // The answer of held_[k], tracked `back` steps before the last: its pose
  // from the particles of that step, averaged over the window when
  // smoothing_average is set. Call for the oldest held frame first; it
  // remembers the pose for the windows of the frames after it.
  FrameResult Smoothed(int k, int back);
  // The estimate of the step `back` steps before the last, given every step
  // since.
  Estimate SmoothedEstimate(int back) const;

  SessionConfig config_;
  Camera camera_;
  JpegDecoder decoder_;
  std::unique_ptr<EvidenceExtractor> extractor_;
  std::unique_ptr<ParticleFilter> filter_;
  TrackMonitor monitor_;
  TrackMonitor recovery_monitor_;
  std::unique_ptr<FixedLagSmoother> smoother_;  // null when smoothing_lag 0
  std::deque<FrameResult> held_;  // tracked, not yet answered; oldest first
  std::vector<FrameResult> smoothed_;  // final, not yet taken
  // The smoothed poses (joints minus the pelvis, mm) of the last
  // smoothing_lag frames answered, oldest first: the earlier half of a
  // window.
  struct AnsweredPose {
    int64_t frame_index = 0;
    Joints relative;
  };
  std::deque<AnsweredPose> answered_;
  ImageEvidence last_evidence_;
  int64_t frames_processed_ = 0, frames_failed_ = 0, last_frame_index_ = -1;
  int particle_cap_ = std::numeric_limits<int>::max();  // SetParticleCap's
  // The look-ahead: the next frame's evidence, made beside a filter step.
  JpegDecoder side_decoder_;
  std::string lookahead_jpeg_;
  cv::Rect lookahead_near_;
  int lookahead_person_height_px_ = 0;
  std::optional<PreparedFrame> lookahead_;
  SideTask side_;  // last: its thread stops before the members it reads go
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_TRACKING_SESSION_H_
