#include "client/track_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/jpeg_frames.h"
#include "client/replay_command.h"
#include "core/formats/humaneva.h"
#include "core/support/text_file.h"
#include "core/tracking/metrics.h"
#include "core/tracking/motion_model.h"
#include "core/tracking/representation_floor.h"
#include "core/tracking/tracking_session.h"

namespace posestream::client {
namespace {

absl::Status ApplyConstraints(const std::string& c,
                              core::ParticleFilter::Options* f) {
  if (c == "both") {
    f->limb_constraint = f->joint_constraint = true;
  } else if (c == "limb") {
    f->limb_constraint = true;
    f->joint_constraint = false;
  } else if (c == "joint") {
    f->limb_constraint = false;
    f->joint_constraint = true;
  } else if (c == "none") {
    // The paper's "no criteria": the ground bound goes too.
    f->limb_constraint = f->joint_constraint = f->ground_constraint = false;
  } else {
    return absl::InvalidArgumentError(absl::StrCat(
        "track: --constraints must be both, limb, joint or none, got '", c,
        "'"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status RunTrack(const TrackCommandOptions& o) {
  if (o.dataset.empty() || o.model.empty() || o.out.empty()) {
    return absl::InvalidArgumentError(
        "track: --dataset, --model and --out are required");
  }
  if (o.init != "ground_truth" && o.init != "auto") {
    return absl::InvalidArgumentError(absl::StrCat(
        "track: --init must be ground_truth or auto, got '", o.init, "'"));
  }
  core::ParticleFilter::Options filter_options = o.filter;
  if (absl::Status s = ApplyConstraints(o.constraints, &filter_options);
      !s.ok())
    return s;
  const core::TrialId id{o.subject, o.action, o.trial, o.camera};
  absl::StatusOr<core::TrialData> trial = core::ReadTrial(o.dataset, id);
  if (!trial.ok()) return trial.status();
  if (o.init == "ground_truth" &&
      (!trial->ground_truth || trial->ground_truth->size() == 0)) {
    return absl::FailedPreconditionError(
        "track: --init ground_truth needs the video's ground truth");
  }
  absl::StatusOr<core::MotionModel> model = core::LoadMotionModel(o.model);
  if (!model.ok()) return model.status();
  // The background as a replay sends it: the first frames as JPEG, decoded like
  // the server does.
  absl::StatusOr<JpegFrames> background_jpeg = ReadJpegFrames(
      trial->background_path, 0, ReplaySource{}.background_frames - 1);
  if (!background_jpeg.ok()) return background_jpeg.status();
  absl::StatusOr<std::vector<cv::Mat>> background =
      DecodeJpegFrames(*background_jpeg, o.evidence.reduction);
  if (!background.ok()) return background.status();
  core::SessionConfig config;
  config.camera = trial->calibration;
  config.model = *model;
  config.filter = filter_options;
  config.evidence = o.evidence;
  config.reseed_fraction = o.reseed_fraction;
  config.min_survivors_while_tracking = o.min_survivors_tracking;
  config.particles_while_tracking = o.particles_while_tracking;
  config.monitor = o.monitor;
  config.smoothing_lag = o.smoothing_lag;
  config.smoothing_average = o.smoothing_average;
  if (o.smoothing_method == "backward") {
    config.smoothing_method = core::FixedLagSmoother::Method::kBackward;
  } else if (o.smoothing_method != "ancestry") {
    return absl::InvalidArgumentError(absl::StrCat(
        "track: --smoothing_method must be ancestry or backward, got '",
        o.smoothing_method, "'"));
  }
  if (o.init == "ground_truth")
    config.initial_pose = trial->ground_truth->poses.front();
  absl::StatusOr<std::unique_ptr<core::TrackingSession>> session =
      core::TrackingSession::Create(config, *background);
  if (!session.ok()) return session.status();
  // The frames as the server receives them: the same JPEG bytes through the
  // same decoder, so that `track` and a replay through the server agree
  // exactly.
  absl::StatusOr<JpegFrames> video = ReadJpegFrames(
      trial->video_path, 0, o.max_frames >= 0 ? o.max_frames - 1 : -1);
  if (!video.ok()) return video.status();
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec)
    return absl::UnavailableError(absl::StrCat(o.out, ": ", ec.message()));

  const core::Likelihood& lik = (*session)->filter().likelihood();
  const int64_t first_truth = trial->ground_truth && trial->ground_truth->size()
                                  ? trial->ground_truth->frames[0]
                                  : 0;
  core::PoseSequence poses;
  core::MetricsAccumulator metrics;
  // The best pose the model can express for each true pose: the floor under
  // the tracker's error.
  core::MetricsAccumulator floor;
  std::string per_frame =
      "frame,joint_error_mm,max_joint_error_mm,position_error_mm,rot_x_deg,rot_"
      "y_deg,rot_z_deg,mpjpe_mm,"
      "effective_sample_size,particles_evaluated,particles_pruned,extra_rounds,"
      "criteria_fallback,"
      "truth_passes_limb,truth_passes_joint,evidence_ms,filter_ms,confidence,"
      "track_state,floor_joint_error_mm,floor_max_joint_error_mm,"
      "particles_used,lag_frames,answer_effective_sample_size,overlap,"
      "head_foot_agreement,depth_agreement\n";
  int64_t truth_frames = 0, truth_limb = 0, truth_joint = 0, truth_both = 0,
          evaluated = 0, pruned = 0;
  double evidence_s = 0, filter_s = 0;
  // The state against the truth: is a bad answer flagged, a good one not?
  int64_t frames_by_state[3] = {0, 0, 0}, above_300 = 0, above_300_flagged = 0,
          below_100 = 0, below_100_tracking = 0;
  // One answer: its accuracy, its row. With a smoothing lag answers come
  // K frames after their frame (and the last K at the end), in frame order.
  struct TruthPasses {
    bool limb = false, joint = false;
  };
  std::map<int64_t, TruthPasses> truth_passes;
  auto answer = [&](const core::FrameResult& result) -> absl::Status {
    const int64_t f = result.frame_index;
    const core::Estimate& est = result.estimate;
    evidence_s += 1e-6 * result.evidence_us;
    filter_s += 1e-6 * result.filter_us;
    evaluated += est.particles_evaluated;
    pruned += est.particles_pruned;
    poses.Append(f, est.joints);
    std::string row = absl::StrCat(f);
    const core::Joints* truth =
        trial->ground_truth ? trial->ground_truth->Find(f) : nullptr;
    bool limb_ok = false, joint_ok = false;
    if (truth) {
      limb_ok = truth_passes[f].limb;
      joint_ok = truth_passes[f].joint;
      truth_passes.erase(f);
    }
    std::string floor_columns = ",,";
    const core::TrackState state = result.quality.state;
    ++frames_by_state[static_cast<int>(state)];
    if (truth) {
      const core::FrameMeasures m = core::MeasureFrame(est.joints, *truth);
      metrics.Add(m);
      if (m.mpjpe > 300) {
        ++above_300;
        above_300_flagged += state != core::TrackState::kTracking;
      } else if (m.mpjpe < 100) {
        ++below_100;
        below_100_tracking += state == core::TrackState::kTracking;
      }
      absl::StatusOr<core::Joints> best =
          core::BestExpressiblePose(*model, *truth);
      if (!best.ok())
        return absl::Status(best.status().code(),
                            absl::StrCat("frame ", f, "'s ground truth: ",
                                         best.status().message()));
      const core::FrameMeasures fm = core::MeasureFrame(*best, *truth);
      floor.Add(fm);
      floor_columns =
          absl::StrFormat(",%.3f,%.3f", fm.joint_error, fm.max_joint_error);
      ++truth_frames;
      truth_limb += limb_ok;
      truth_joint += joint_ok;
      truth_both += limb_ok && joint_ok;
      absl::StrAppendFormat(&row, ",%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f",
                            m.joint_error, m.max_joint_error, m.position_error,
                            m.rotation_error_deg[0], m.rotation_error_deg[1],
                            m.rotation_error_deg[2], m.mpjpe);
    } else {
      row += ",,,,,,,";
    }
    absl::StrAppendFormat(&row, ",%.2f,%d,%d,%d,%d,%d,%d,%.3f,%.3f,%.4f,%s",
                          est.effective_sample_size, est.particles_evaluated,
                          est.particles_pruned, est.extra_rounds,
                          est.criteria_fallback, truth ? limb_ok : 0,
                          truth ? joint_ok : 0, 1e-3 * result.evidence_us,
                          1e-3 * result.filter_us, result.quality.confidence,
                          core::TrackStateName(state));
    absl::StrAppendFormat(&row, "%s,%d,%d,%.2f,%.4f,%.4f,%.4f\n",
                          floor_columns, est.particles_used, result.lag_frames,
                          result.answer_effective_sample_size,
                          result.quality.overlap,
                          result.quality.head_foot_agreement,
                          result.quality.depth_agreement);
    per_frame += row;
    return absl::OkStatus();
  };
  // frames/s is by the wall clock over the whole loop (decode included): with
  // a look-ahead, evidence and filter overlap and their times do not add up.
  const auto loop_start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < video->jpeg.size(); ++i) {
    const int64_t f = video->indices[i];
    if (o.init == "ground_truth" && f < first_truth) continue;
    // With more than one thread, the next frame's evidence is made beside
    // this frame's filter step (the answers are the same).
    const std::string_view next =
        o.filter.threads > 1 && i + 1 < video->jpeg.size()
            ? std::string_view(video->jpeg[i + 1])
            : std::string_view();
    absl::StatusOr<core::FrameResult> tracked =
        (*session)->ProcessJpeg(f, video->jpeg[i], next);
    if (!tracked.ok())
      return absl::Status(
          tracked.status().code(),
          absl::StrCat("frame ", f, ": ", tracked.status().message()));
    // Whether the truth passes the criteria is a matter of this frame's
    // evidence, so it is judged now, even when the answer comes later.
    const core::Joints* frame_truth =
        trial->ground_truth ? trial->ground_truth->Find(f) : nullptr;
    if (frame_truth) {
      core::Joints2d px;
      TruthPasses& passes = truth_passes[f];
      if (lik.ProjectJoints(*frame_truth, &px)) {
        passes.limb = lik.LimbsInside(px, (*session)->last_evidence());
        passes.joint = lik.HeadAndFootInBounds(px, (*session)->last_evidence());
      }
    }
    if (o.smoothing_lag == 0) {
      if (absl::Status s = answer(*tracked); !s.ok()) return s;
    } else {
      for (const core::FrameResult& r : (*session)->TakeSmoothed()) {
        if (absl::Status s = answer(r); !s.ok()) return s;
      }
    }
  }
  // The last frames of the video are answered with what followed them.
  for (const core::FrameResult& r : (*session)->FlushSmoothed()) {
    if (absl::Status s = answer(r); !s.ok()) return s;
  }

  const double loop_s = std::chrono::duration<double>(
                            std::chrono::steady_clock::now() - loop_start)
                            .count();
  if (poses.size() == 0)
    return absl::FailedPreconditionError("track: no frame was tracked");
  const std::string dir = o.out;
  if (absl::Status s = core::WritePoseCsv(dir + "/poses.csv", poses); !s.ok())
    return s;
  if (absl::Status s = core::WriteTextFile(dir + "/per_frame.csv", per_frame);
      !s.ok())
    return s;

  const double frames = static_cast<double>(poses.size());
  const auto rot = metrics.RotationErrorDeg();
  const auto per_joint = metrics.PerJoint();
  std::string joints_json;
  for (int j = 1; j < core::kNumJoints; ++j) {
    absl::StrAppendFormat(&joints_json, "%s\"%s\": %.3f", j > 1 ? ", " : "",
                          core::kJointNames[j], per_joint[j - 1].mean);
  }
  auto fraction = [truth_frames](int64_t k) {
    return truth_frames ? static_cast<double>(k) / truth_frames : 0.0;
  };
  int leg_phase_known = 0;
  const double leg_phase_agrees = metrics.LegPhaseAgreement(&leg_phase_known);
  const std::string json = absl::StrFormat(
      "{\n  \"video\": \"%s\",\n  \"algorithm\": \"%s\",\n  \"constraints\": "
      "\"%s\",\n  \"init\": \"%s\",\n  \"smoothing_lag\": %d,\n  "
      "\"smoothing_method\": \"%s\",\n  \"smoothing_average\": %s,\n"
      "  \"particles\": %d,\n  \"seed\": %d,\n  \"frames\": %d,\n  "
      "\"frames_with_truth\": %d,\n"
      "  \"joint_error_mm\": %s,\n  \"max_joint_error_mm\": %s,\n  "
      "\"position_error_mm\": %s,\n"
      "  \"rotation_error_deg\": {\"x\": %s, \"y\": %s, \"z\": %s},\n  "
      "\"mpjpe_mm\": %s,\n"
      "  \"representation_floor\": {\"joint_error_mm\": %s, "
      "\"max_joint_error_mm\": %s},\n"
      "  \"leg_phase\": {\"frames_known\": %d, \"agrees\": %.4f},\n"
      "  \"per_joint_error_mm\": {%s},\n  \"longest_run_above_150mm\": %d,\n"
      "  \"truth_passes\": {\"limb\": %.4f, \"joint\": %.4f, \"both\": %.4f},\n"
      "  \"particles_evaluated_per_frame\": %.1f,\n  "
      "\"particles_pruned_per_frame\": %.1f,\n"
      "  \"frames_per_second\": %.2f,\n  \"evidence_ms_per_frame\": %.3f,\n  "
      "\"filter_ms_per_frame\": %.3f,\n"
      "  \"track_states\": {\"tracking\": %d, \"lost\": %d, "
      "\"reacquiring\": %d},\n  \"reacquisitions\": %d,\n"
      "  \"state_vs_truth\": {\"frames_mpjpe_above_300mm\": %d, "
      "\"flagged_above_300mm\": %.4f, \"frames_mpjpe_below_100mm\": %d, "
      "\"tracking_below_100mm\": %.4f}\n}\n",
      id.Stem(), core::AlgorithmName(filter_options.algorithm), o.constraints,
      o.init, o.smoothing_lag, o.smoothing_method,
      o.smoothing_average ? "true" : "false", filter_options.num_particles,
      filter_options.seed, poses.size(), metrics.count(),
      core::MeanStdJson(metrics.JointError()),
      core::MeanStdJson(metrics.MaxJointError()),
      core::MeanStdJson(metrics.PositionError()), core::MeanStdJson(rot[0]),
      core::MeanStdJson(rot[1]), core::MeanStdJson(rot[2]),
      core::MeanStdJson(metrics.Mpjpe()), core::MeanStdJson(floor.JointError()),
      core::MeanStdJson(floor.MaxJointError()), leg_phase_known,
      leg_phase_agrees, joints_json, metrics.LongestRunAbove(150),
      fraction(truth_limb), fraction(truth_joint), fraction(truth_both),
      evaluated / frames, pruned / frames, frames / loop_s,
      1e3 * evidence_s / frames, 1e3 * filter_s / frames, frames_by_state[0],
      frames_by_state[1], frames_by_state[2],
      (*session)->monitor_state().reacquisitions, above_300,
      above_300 ? static_cast<double>(above_300_flagged) / above_300 : 1.0,
      below_100,
      below_100 ? static_cast<double>(below_100_tracking) / below_100 : 1.0);
  if (absl::Status s = core::WriteTextFile(dir + "/metrics.json", json);
      !s.ok())
    return s;
  std::printf(
      "%s %s: %d frames, joint error %.1f mm (max %.1f; the model's floor "
      "%.1f), position %.1f mm, "
      "heading %.1f deg, "
      "truth passes criteria %.1f %%, %.1f frames/s -> %s\n",
      id.Stem().c_str(), core::AlgorithmName(filter_options.algorithm),
      static_cast<int>(poses.size()), metrics.JointError().mean,
      metrics.MaxJointError().mean, floor.JointError().mean,
      metrics.PositionError().mean, rot[2].mean, 100 * fraction(truth_both),
      frames / loop_s, dir.c_str());
  return absl::OkStatus();
}

}  // namespace posestream::client
