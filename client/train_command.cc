#include "client/train_command.h"

#include <algorithm>
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/evidence/image_evidence.h"
#include "core/formats/humaneva.h"
#include "core/formats/pose_audit.h"
#include "core/tracking/likelihood.h"
#include "core/tracking/motion_model.h"

namespace posestream::client {
namespace {

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(at);
  const double f = at - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// Every tenth training frame's evidence with its true pose, for fitting the
// body shape.
struct ShapeSample {
  core::ImageEvidence evidence;
  core::Joints truth;
  int camera;
};

// Head and lower-ankle positions in the real silhouette's box of every training
// frame, and a sample of frames for the shape fit.
absl::Status CollectHeadFoot(const TrainCommandOptions& o,
                             const std::string& camera,
                             std::vector<double>* head,
                             std::vector<double>* foot,
                             std::vector<core::Camera>* cameras,
                             std::vector<ShapeSample>* shape_samples) {
  core::TrialReadOptions need_truth;
  need_truth.require_ground_truth = true;
  absl::StatusOr<core::TrialData> trial = core::ReadTrial(
      o.dataset, core::TrialId{o.subject, o.action, o.trial, camera},
      need_truth);
  if (!trial.ok()) return trial.status();
  absl::StatusOr<core::Camera> cam = core::Camera::Create(trial->calibration);
  if (!cam.ok()) return cam.status();
  absl::StatusOr<std::vector<cv::Mat>> background =
      core::ReadVideoFrames(trial->background_path, 300);
  if (!background.ok()) return background.status();
  absl::StatusOr<std::unique_ptr<core::EvidenceExtractor>> extractor =
      core::EvidenceExtractor::Create({}, *background);
  if (!extractor.ok()) return extractor.status();
  absl::StatusOr<core::VideoReader> video =
      core::VideoReader::Open(trial->video_path);
  if (!video.ok()) return video.status();
  cameras->push_back(*cam);
  cv::Mat frame;
  for (int64_t f = 0; video->Read(&frame); ++f) {
    const core::Joints* truth = trial->ground_truth->Find(f);
    if (!truth) continue;
    // The silhouette box exactly as the tracker will see it (frame px).
    absl::StatusOr<core::ImageEvidence> e = (*extractor)->Extract(frame);
    if (!e.ok()) return e.status();
    if (!e->has_person) continue;
    const cv::Rect box = e->bounds;
    if (f % 10 == 0)
      shape_samples->push_back(
          {std::move(*e), *truth, static_cast<int>(cameras->size()) - 1});
    core::Joints2d px;
    bool visible = true;
    for (int j = 0; j < core::kNumJoints && visible; ++j) {
      const auto p = cam->Project(truth->col(j));
      visible = p.has_value();
      if (visible) px.col(j) = *p;
    }
    if (!visible) continue;
    double h, ft;
    core::Likelihood::NormalisedHeadFoot(px, box, &h, &ft);
    head->push_back(h);
    foot->push_back(ft);
  }
  return absl::OkStatus();
}

core::BodyShape ScaledShape(const core::BodyShape& shape, double k) {
  core::BodyShape out = shape;
  for (core::PartShape& p : out.parts) {
    p.proximal_width *= k;
    p.distal_width *= k;
    p.proximal_depth *= k;
    p.distal_depth *= k;
  }
  return out;
}

// The cross-section scale of the body model whose rendered silhouettes of the
// true poses best match the training videos' silhouettes (least mean E_sil):
// people are wider than the default model in clothes, and a too-thin model is
// pulled towards the camera.
absl::StatusOr<double> FitShapeScale(const core::MotionModel& model,
                                     const std::vector<core::Camera>& cameras,
                                     const std::vector<ShapeSample>& samples,
                                     std::string* report) {
  double best_scale = 1, best_cost = 1e30;
  for (double k = 0.8; k <= 1.6001; k += 0.05) {
    const core::BodyShape shape = ScaledShape(model.shape, k);
    std::vector<std::unique_ptr<core::Likelihood>> lik;
    for (const core::Camera& c : cameras) {
      // The solid's own outline: the tracker may draw it wider
      // (Likelihood::Options::tangent_widen), the fit measures the body.
      core::Likelihood::Options exact;
      exact.tangent_widen = 1;
      absl::StatusOr<std::unique_ptr<core::Likelihood>> l =
          core::Likelihood::Create(exact, c, shape, model.joint_bounds,
                                   samples.front().evidence.scale);
      if (!l.ok()) return l.status();
      lik.push_back(std::move(*l));
    }
    double sum = 0;
    for (const ShapeSample& s : samples)
      sum += lik[s.camera]->Evaluate(s.truth, s.evidence).e_sil;
    const double mean = sum / samples.size();
    absl::StrAppendFormat(report, "%s%.2f:%.4f", report->empty() ? "" : " ", k,
                          mean);
    if (mean < best_cost) {
      best_cost = mean;
      best_scale = k;
    }
  }
  return best_scale;
}

// Audits one ground-truth file, prints its faults by frame, and refuses it
// or repairs it; returns the number of joints rebuilt.
absl::StatusOr<int> AuditTrainingPoses(const std::string& path,
                                       const TrainCommandOptions& o,
                                       core::PoseSequence* poses) {
  const core::PoseAudit audit = core::AuditPoses(*poses);
  if (audit.faults.empty()) return 0;
  constexpr std::size_t kShown = 10;
  for (std::size_t i = 0; i < audit.faults.size() && i < kShown; ++i) {
    const core::PoseFault& f = audit.faults[i];
    std::fprintf(stderr, "train: %s frame %lld: %s\n", path.c_str(),
                 static_cast<long long>(f.frame), f.what.c_str());
  }
  if (audit.faults.size() > kShown)
    std::fprintf(stderr, "train: %s: ... and %zu more faults\n", path.c_str(),
                 audit.faults.size() - kShown);
  const std::string summary = absl::StrFormat(
      "%s: %d of %d frames (%.1f %%) hold poses no person can take", path,
      audit.frames_failing, audit.frames_checked,
      100 * audit.share_failing());
  if (!o.repair) {
    if (audit.share_failing() > o.max_failing_share) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "train: %s (at most %.1f %% allowed); --repair rebuilds the "
          "failing joints from their parents",
          summary, 100 * o.max_failing_share));
    }
    std::fprintf(stderr, "train: warning: %s; kept as they are\n",
                 summary.c_str());
    return 0;
  }
  std::vector<core::PoseFault> left;
  const int rebuilt = core::RepairPoses(poses, audit, &left);
  std::fprintf(stderr, "train: %s; rebuilt %d joints, %zu faults left\n",
               summary.c_str(), rebuilt, left.size());
  return rebuilt;
}

}  // namespace

absl::Status RunTrain(const TrainCommandOptions& o) {
  if (o.ground_truth.empty() || o.out.empty()) {
    return absl::InvalidArgumentError(
        "train: --ground_truth and --out are required");
  }
  if (!o.dataset.empty() && o.cameras.empty())
    return absl::InvalidArgumentError("train: --dataset needs --cameras");
  if (!(o.bounds_quantile >= 0 && o.bounds_quantile < 0.5) ||
      !(o.bounds_margin >= 0 && o.bounds_margin < 1)) {
    return absl::InvalidArgumentError(
        "train: bounds quantile must be in [0, 0.5) and margin in [0, 1)");
  }
  std::vector<core::PoseSequence> sequences;
  int repaired = 0;
  for (const std::string& path : o.ground_truth) {
    absl::StatusOr<core::PoseSequence> seq = core::ReadPoseCsv(path);
    if (!seq.ok()) return seq.status();
    absl::StatusOr<int> rebuilt = AuditTrainingPoses(path, o, &*seq);
    if (!rebuilt.ok()) return rebuilt.status();
    repaired += *rebuilt;
    sequences.push_back(std::move(*seq));
  }
  core::TrainOptions train;
  train.components = o.components;
  absl::StatusOr<core::MotionModel> model =
      core::TrainMotionModel(sequences, train);
  if (!model.ok()) return model.status();
  model->training = absl::StrCat(
      "motion ", absl::StrJoin(o.ground_truth, ","),
      repaired ? absl::StrCat(" (", repaired, " joints repaired)") : "",
      "; images ",
      o.dataset.empty() ? std::string("none")
                        : absl::StrCat(o.dataset, " ", o.subject, " ", o.action,
                                       "_", o.trial, " cameras ",
                                       absl::StrJoin(o.cameras, ",")));
  if (o.dataset.empty()) {
    std::fprintf(stderr,
                 "train: warning: no --dataset, so no training videos: "
                 "criterion II keeps default bounds and the body shape is "
                 "not fitted; such a model tracks far worse (give --dataset "
                 "ROOT --subject S --cameras C1,...)\n");
  }
  if (!o.dataset.empty()) {
    std::vector<double> head, foot;
    std::vector<core::Camera> cameras;
    std::vector<ShapeSample> shape_samples;
    for (const std::string& camera : o.cameras) {
      if (absl::Status s = CollectHeadFoot(o, camera, &head, &foot, &cameras,
                                           &shape_samples);
          !s.ok())
        return s;
    }
    if (!shape_samples.empty()) {
      std::string report;
      absl::StatusOr<double> scale =
          FitShapeScale(*model, cameras, shape_samples, &report);
      if (!scale.ok()) return scale.status();
      model->shape = ScaledShape(model->shape, *scale);
      std::printf(
          "body shape: cross-sections scaled by %.2f (mean E_sil of the true "
          "poses over %zu frames: %s)\n",
          *scale, shape_samples.size(), report.c_str());
    }
    if (head.size() < 20) {
      return absl::FailedPreconditionError(
          absl::StrCat("train: only ", head.size(),
                       " training frames had a silhouette; need at least 20"));
    }
    core::JointBounds& b = model->joint_bounds;
    b.head_min = Quantile(head, o.bounds_quantile) - o.bounds_margin;
    b.head_max = Quantile(head, 1 - o.bounds_quantile) + o.bounds_margin;
    b.foot_min = Quantile(foot, o.bounds_quantile) - o.bounds_margin;
    b.foot_max = Quantile(foot, 1 - o.bounds_quantile) + o.bounds_margin;
    b.source = absl::StrCat(
        "silhouettes of ", head.size(), " training frames (", o.action, "_",
        o.trial, ", cameras ", absl::StrJoin(o.cameras, ","), "), quantiles ",
        o.bounds_quantile, "/", 1 - o.bounds_quantile, " widened by ",
        o.bounds_margin);
  }
  if (absl::Status s = core::SaveMotionModel(o.out, *model); !s.ok()) return s;
  const core::JointBounds& b = model->joint_bounds;
  std::printf(
      "motion model: %d components keep %.1f %% of the variance; criterion II "
      "head y in [%.3f, %.3f], "
      "foot y in [%.3f, %.3f] (%s)\nwrote %s\n",
      model->dims(), 100 * model->explained_variance, b.head_min, b.head_max,
      b.foot_min, b.foot_max, b.source.c_str(), o.out.c_str());
  return absl::OkStatus();
}

}  // namespace posestream::client
