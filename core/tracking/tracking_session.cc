#include "core/tracking/tracking_session.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"

namespace posestream::core {
namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

absl::StatusOr<std::unique_ptr<TrackingSession>> TrackingSession::Create(
    const SessionConfig& config, const std::vector<cv::Mat>& background) {
  absl::StatusOr<Camera> camera = Camera::Create(config.camera);
  if (!camera.ok()) return camera.status();
  absl::StatusOr<std::unique_ptr<BackgroundModel>> model =
      EvidenceExtractor::LearnBackground(
          config.evidence, background,
          cv::Size(camera->width(), camera->height()));
  if (!model.ok()) return model.status();
  return Create(config, std::move(*model));
}

absl::StatusOr<std::unique_ptr<TrackingSession>> TrackingSession::Create(
    const SessionConfig& config, std::unique_ptr<BackgroundModel> background) {
  absl::StatusOr<Camera> camera = Camera::Create(config.camera);
  if (!camera.ok()) return camera.status();
  if (absl::Status s = config.jpeg.Validate(); !s.ok()) return s;
  if (absl::Status s = config.evidence.Validate(); !s.ok()) return s;
  const cv::Size frame(camera->width(), camera->height());
  const cv::Size grid = config.evidence.GridSize(frame);
  if (grid.width * config.evidence.reduction != frame.width ||
      grid.height * config.evidence.reduction != frame.height) {
    return absl::InvalidArgumentError(
        absl::StrCat("the camera's ", frame.width, "x", frame.height,
                     " px do not divide by the evidence reduction ",
                     config.evidence.reduction));
  }
  if (background && background->size() != grid) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the background is ", background->size().width, "x",
        background->size().height, ", the evidence grid of the ", frame.width,
        "x", frame.height, " camera is ", grid.width, "x", grid.height));
  }
  absl::StatusOr<std::unique_ptr<EvidenceExtractor>> extractor =
      EvidenceExtractor::Create(config.evidence, std::move(background));
  if (!extractor.ok()) return extractor.status();
  absl::StatusOr<std::unique_ptr<ParticleFilter>> filter =
      ParticleFilter::Create(config.filter, config.model, *camera,
                             config.evidence.render_scale);
  if (!filter.ok()) return filter.status();
  if (absl::Status s = config.monitor.Validate(); !s.ok()) return s;
  if (absl::Status s = config.recovery_monitor.Validate(); !s.ok()) return s;
  if (!(config.reseed_fraction >= 0 && config.reseed_fraction <= 1))
    return absl::InvalidArgumentError("reseed_fraction must be in [0, 1]");
  if (config.particles_while_tracking < 0 ||
      config.particles_while_tracking > config.filter.num_particles)
    return absl::InvalidArgumentError(absl::StrCat(
        "particles_while_tracking must be in 0..", config.filter.num_particles,
        " (the particle count), got ", config.particles_while_tracking));
  if (!(config.min_survivors_while_tracking >= 0 &&
        config.min_survivors_while_tracking <= 1))
    return absl::InvalidArgumentError(
        "min_survivors_while_tracking must be in [0, 1]");
  if (config.max_prediction_steps < 1 ||
      config.max_prediction_steps > SessionConfig::kMaxPredictionSteps)
    return absl::InvalidArgumentError(absl::StrCat(
        "max_prediction_steps must be in 1..",
        SessionConfig::kMaxPredictionSteps, ", got ",
        config.max_prediction_steps));
  FixedLagSmoother::Options smoothing;
  smoothing.lag = config.smoothing_lag;
  if (absl::Status s = smoothing.Validate(); !s.ok()) return s;
  if (config.initial_pose && !StateFromJoints(*config.initial_pose).ok()) {
    return absl::InvalidArgumentError(
        "initial pose is degenerate or not finite");
  }
  return std::unique_ptr<TrackingSession>(new TrackingSession(
      config, *camera, std::move(*extractor), std::move(*filter)));
}

TrackingSession::TrackingSession(const SessionConfig& config,
                                 const Camera& camera,
                                 std::unique_ptr<EvidenceExtractor> extractor,
                                 std::unique_ptr<ParticleFilter> filter)
    : config_(config),
      camera_(camera),
      decoder_(config.jpeg),
      extractor_(std::move(extractor)),
      filter_(std::move(filter)),
      monitor_(config.monitor),
      recovery_monitor_(config.recovery_monitor),
      side_decoder_(config.jpeg) {
  if (config.smoothing_lag > 0) {
    FixedLagSmoother::Options o;
    o.lag = config.smoothing_lag;
    o.method = config.smoothing_method;
    if (o.method == FixedLagSmoother::Method::kBackward)
      o.transition = filter_->SmoothingTransition();
    smoother_ = *FixedLagSmoother::Create(o);
  }
}

SessionState TrackingSession::ExportState() const {
  SessionState s;
  s.filter = filter_->ExportState();
  s.frames_processed = frames_processed_;
  s.frames_failed = frames_failed_;
  s.last_frame_index = last_frame_index_;
  s.last_silhouette = last_evidence_.bounds;
  s.person_height_px = last_evidence_.person_height_px;
  s.monitor = monitor_.state();
  s.recovery_monitor = recovery_monitor_.state();
  return s;
}

absl::Status TrackingSession::RestoreState(const SessionState& s) {
  if (s.frames_processed < 0 || s.frames_failed < 0 || s.last_frame_index < -1)
    return absl::InvalidArgumentError("session state has negative counts");
  const cv::Rect frame(0, 0, camera_.width(), camera_.height());
  if ((s.last_silhouette & frame) != s.last_silhouette)
    return absl::InvalidArgumentError(
        "session state's silhouette box is outside the frame");
  if (s.person_height_px < 0 || s.person_height_px > 4 * camera_.height())
    return absl::InvalidArgumentError(
        "session state's person height is not in 0..4 frame heights");
  for (const TrackMonitorState* m : {&s.monitor, &s.recovery_monitor}) {
    if (m->bad_streak < 0 || m->good_streak < 0 || m->reacquisitions < 0 ||
        m->frames_lost < 0)
      return absl::InvalidArgumentError("session state has negative counts");
  }
  if (absl::Status st = filter_->RestoreState(s.filter); !st.ok()) return st;
  monitor_.Restore(s.monitor);
  recovery_monitor_.Restore(s.recovery_monitor);
  frames_processed_ = s.frames_processed;
  frames_failed_ = s.frames_failed;
  last_frame_index_ = s.last_frame_index;
  last_evidence_ = ImageEvidence();
  lookahead_.reset();
  // The particle history is not in a snapshot: the held answers cannot be
  // smoothed on, and smoothing starts afresh.
  held_.clear();
  smoothed_.clear();
  answered_.clear();
  if (smoother_) smoother_->Clear();
  last_evidence_.bounds = s.last_silhouette;
  last_evidence_.has_person = s.last_silhouette.area() > 0;
  last_evidence_.person_height_px = s.person_height_px;
  return absl::OkStatus();
}

absl::Status TrackingSession::CheckIndex(int64_t frame_index) const {
  if (frame_index < 0)
    return absl::InvalidArgumentError(
        absl::StrCat("frame index ", frame_index, " is negative"));
  if (frame_index <= last_frame_index_) {
    return absl::InvalidArgumentError(
        absl::StrCat("frame index ", frame_index, " does not follow ",
                     last_frame_index_, " (indices must increase)"));
  }
  return absl::OkStatus();
}

TrackingSession::PreparedFrame TrackingSession::Prepare(
    const JpegDecoder& decoder, std::string_view jpeg,
    const cv::Rect& near, int person_height_px) const {
  PreparedFrame p;
  const int64_t t0 = NowNs();
  absl::StatusOr<cv::Mat> bgr =
      decoder.Decode(jpeg, cv::Size(camera_.width(), camera_.height()),
                     config_.evidence.reduction);
  const int64_t t1 = NowNs();
  p.decode_us = (t1 - t0) / 1000;
  if (!bgr.ok()) {
    p.evidence = bgr.status();
    return p;
  }
  p.evidence = extractor_->Extract(*bgr, near, person_height_px);
  p.evidence_us = (NowNs() - t1) / 1000;
  return p;
}

absl::StatusOr<FrameResult> TrackingSession::ProcessJpeg(
    int64_t frame_index, std::string_view jpeg, std::string_view next_jpeg) {
  const int64_t start = NowNs();
  if (absl::Status s = CheckIndex(frame_index); !s.ok()) {
    ++frames_failed_;
    return s;
  }
  PreparedFrame p;
  if (lookahead_ && lookahead_near_ == last_evidence_.bounds &&
      lookahead_person_height_px_ == last_evidence_.person_height_px &&
      lookahead_jpeg_ == jpeg) {
    p = std::move(*lookahead_);
  } else {
    p = Prepare(decoder_, jpeg, last_evidence_.bounds,
                last_evidence_.person_height_px);
  }
  lookahead_.reset();
  if (!p.evidence.ok()) {
    ++frames_failed_;
    return p.evidence.status();
  }
  if (!next_jpeg.empty()) {
    // If this frame is tracked, the next one is searched near its silhouette.
    lookahead_jpeg_.assign(next_jpeg);
    lookahead_near_ = p.evidence->bounds;
    lookahead_person_height_px_ = p.evidence->person_height_px;
    side_.Start([this] {
      lookahead_ = Prepare(side_decoder_, lookahead_jpeg_, lookahead_near_,
                           lookahead_person_height_px_);
    });
  }
  absl::StatusOr<FrameResult> result =
      Track(frame_index, std::move(*p.evidence), p, start);
  side_.Wait();
  return result;
}

absl::StatusOr<FrameResult> TrackingSession::Track(int64_t frame_index,
                                                   ImageEvidence evidence,
                                                   const PreparedFrame& costs,
                                                   int64_t start_ns) {
  const int64_t t1 = NowNs();
  int steps = static_cast<int>(std::min<int64_t>(
      frame_index - last_frame_index_, config_.max_prediction_steps));
  if (!filter_->initialised()) {
    const absl::Status s = config_.initial_pose
                               ? filter_->InitFromJoints(*config_.initial_pose)
                               : filter_->InitFromEvidence(evidence);
    if (!s.ok()) {
      ++frames_failed_;
      return s;
    }
    steps = 0;  // the filter starts on this frame's pose and still weighs this
                // frame
  }
  FrameResult r;
  r.frame_index = frame_index;
  // The filter's recovery follows its own, slower monitor (SessionConfig).
  const TrackState recovery = recovery_monitor_.state().state;
  if (recovery == TrackState::kLost)
    filter_->RequestReseed(config_.reseed_fraction);
  filter_->SetParticleCap(
      recovery == TrackState::kTracking &&
              config_.particles_while_tracking > 0
          ? std::min(particle_cap_, config_.particles_while_tracking)
          : particle_cap_);
  // Decided by the state before this frame, which a snapshot keeps.
  filter_->SetMinSurvivorsFraction(
      recovery == TrackState::kTracking
          ? std::min(config_.min_survivors_while_tracking,
                     config_.filter.min_survivors_fraction)
          : config_.filter.min_survivors_fraction);
  r.estimate = filter_->Step(evidence, steps);
  r.answer_effective_sample_size = r.estimate.effective_sample_size;
  // How well the answer explains this frame's silhouette: one more render.
  const LikelihoodTerms fit =
      filter_->likelihood().Evaluate(r.estimate.joints, evidence);
  const int64_t t2 = NowNs();
  for (int j = 0; j < kNumJoints; ++j) {
    r.joints_2d.col(j) = camera_.Project(r.estimate.joints.col(j))
                             .value_or(Eigen::Vector2d::Zero());
  }
  const double head_foot =
      filter_->likelihood().HeadAndFootAgreement(r.joints_2d, evidence);
  const double depth =
      filter_->likelihood().FootPointAgreement(r.estimate.joints, evidence);
  r.quality = monitor_.Update(evidence.has_person, fit.model_on_silhouette,
                              fit.silhouette_covered, head_foot,
                              r.estimate.criteria_fallback, depth);
  recovery_monitor_.Update(evidence.has_person, fit.model_on_silhouette,
                           fit.silhouette_covered, head_foot,
                           r.estimate.criteria_fallback, depth);
  r.decode_us = costs.decode_us;
  r.evidence_us = costs.evidence_us;
  r.filter_us = (t2 - t1) / 1000;
  r.total_us = (NowNs() - start_ns) / 1000;
  last_frame_index_ = frame_index;
  last_evidence_ = std::move(evidence);
  ++frames_processed_;
  if (smoother_) Smooth(r);
  return r;
}

void TrackingSession::Smooth(const FrameResult& live) {
  smoother_->Record(filter_->particles(), filter_->weights(),
                    filter_->ancestors());
  held_.push_back(live);
  const int lag = config_.smoothing_lag;
  while (static_cast<int>(held_.size()) > lag) {
    smoothed_.push_back(Smoothed(0, lag));
    held_.pop_front();
  }
}

Estimate TrackingSession::SmoothedEstimate(int back) const {
  return filter_->EstimateOf(smoother_->Particles(back),
                             smoother_->SmoothedWeights(back));
}

namespace {

Joints PelvisRelative(const Joints& joints) {
  return joints.colwise() - joints.col(0);
}

}  // namespace

FrameResult TrackingSession::Smoothed(int k, int back) {
  FrameResult held = held_[k];
  const Estimate s = SmoothedEstimate(back);
  held.answer_effective_sample_size = s.effective_sample_size;
  held.estimate.state = s.state;
  held.estimate.g = s.g;
  held.estimate.joints = s.joints;
  held.lag_frames = back;
  const int lag = config_.smoothing_lag;
  const Joints own = PelvisRelative(s.joints);
  if (config_.smoothing_average) {
    // Only frames in one unbroken run of indices: across a cut the person
    // was somewhere else.
    int later = 0;
    while (later < back && held_[k + later + 1].frame_index ==
                               held.frame_index + later + 1)
      ++later;
    int earlier = 0;
    const int answered = static_cast<int>(answered_.size());
    while (earlier < answered &&
           answered_[answered - 1 - earlier].frame_index ==
               held.frame_index - earlier - 1)
      ++earlier;
    const int half = std::min({lag, later, earlier});
    Joints sum = own;
    for (int j = 1; j <= half; ++j) {
      sum += PelvisRelative(SmoothedEstimate(back - j).joints);
      sum += answered_[answered - j].relative;
    }
    held.estimate.joints =
        (sum / (2 * half + 1)).colwise() + s.joints.col(0);
  }
  answered_.push_back({held.frame_index, own});
  while (static_cast<int>(answered_.size()) > lag) answered_.pop_front();
  for (int j = 0; j < kNumJoints; ++j) {
    held.joints_2d.col(j) = camera_.Project(held.estimate.joints.col(j))
                                .value_or(Eigen::Vector2d::Zero());
  }
  return held;
}

std::vector<FrameResult> TrackingSession::TakeSmoothed() {
  std::vector<FrameResult> out;
  out.swap(smoothed_);
  return out;
}

std::vector<FrameResult> TrackingSession::FlushSmoothed() {
  std::vector<FrameResult> out = TakeSmoothed();
  // held_[k] was tracked held_.size() - 1 - k steps before the last.
  const int n = static_cast<int>(held_.size());
  for (int k = 0; k < n; ++k) out.push_back(Smoothed(k, n - 1 - k));
  held_.clear();
  return out;
}

}  // namespace posestream::core
