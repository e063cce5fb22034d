// posestream: the user's command line. `posestream COMMAND --flags`.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/health_check.h"
#include "client/load_command.h"
#include "client/overlay.h"
#include "client/project_command.h"
#include "client/replay_command.h"
#include "client/track_command.h"
#include "client/train_command.h"
#include "core/concurrency/library_threads.h"
#include "core/synth/synth.h"
#include "core/synth/synth_hard.h"
#include "core/tracking/particle_filter.h"
#include "core/tracking/silhouette_travel.h"
#include "core/tracking/track_quality.h"
#include "proto/proto_conversion.h"

// The filter's own defaults, so that `track` and the server, which takes
// them as they are, track alike.
constexpr posestream::core::ParticleFilter::Options kFilterDefaults{};
// The track command's state flags start from the session's verdict.
constexpr posestream::core::TrackMonitor::Options kVerdict =
    posestream::core::TrackMonitor::Options::Verdict();

// synth
ABSL_FLAG(
    std::string, out, "",
    "Output: dataset root (synth), CSV (project), PNG dir or .avi (overlay)");
ABSL_FLAG(uint64_t, seed, 1,
          "Random seed; the same seed gives the same result");
ABSL_FLAG(std::string, frames, "",
          "synth: frames of each Walking_1 video (600); replay: A:B "
          "(inclusive); load: frames per session (300)");
ABSL_FLAG(int, train_frames, 1500,
          "synth: frames of the Walking_3 training motion and videos");
ABSL_FLAG(int, background_frames, 60, "synth: frames of each background video");
ABSL_FLAG(std::string, cameras, "C1,C2,C3",
          "synth: comma-separated cameras (C1, C2, C3)");
ABSL_FLAG(bool, training_videos, true,
          "synth: also render the Walking_3 videos");
ABSL_FLAG(std::string, suite, "standard",
          "synth: standard (the HumanEva-like dataset) or hard (cuts, "
          "camouflage, occluder, exit, a varied walk and a CMU walk; "
          "docs/DATASET.md), written to its own --out");
ABSL_FLAG(
    std::string, cmu_asf, "",
    "synth --suite hard: CMU skeleton of subject S2's test walk (default: "
    "the repository's tests/data/cmu_mocap_35/35.asf; 'none': no S2)");
ABSL_FLAG(std::string, cmu_amc, "",
          "synth --suite hard: CMU motion (AMC, 120 Hz) of S2's test walk "
          "(default: tests/data/cmu_mocap_35/35_01.amc)");
// project / overlay
ABSL_FLAG(std::string, calibration, "",
          "project, overlay: a HumanEva .cal file");
ABSL_FLAG(std::string, joints, "", "project: pose CSV (world mm)");
ABSL_FLAG(std::string, video, "", "overlay: the video to draw on");
ABSL_FLAG(std::vector<std::string>, poses, {},
          "overlay: pose CSVs, truth first (green, red, blue, yellow)");
ABSL_FLAG(std::string, range, "",
          "overlay: frames A:B (inclusive; either side may be empty)");
ABSL_FLAG(int, every, 1, "overlay: draw every n-th frame");
// train
ABSL_FLAG(std::vector<std::string>, ground_truth, {},
          "train: pose CSVs of the training motion");
ABSL_FLAG(std::string, dataset, "",
          "train, track: HumanEva-layout dataset root");
ABSL_FLAG(std::string, subject, "S1", "train, track: subject");
ABSL_FLAG(std::string, action, "Walking", "train, track: action");
ABSL_FLAG(int, trial, -1,
          "train, track: trial (default 3 for train, 1 for track)");
ABSL_FLAG(std::string, camera, "C1", "track: camera");
ABSL_FLAG(bool, repair, false,
          "train: rebuild the ground truth's impossible joints (a bone far "
          "from its median, the head below the thorax, a jump no person can "
          "make) from their parents instead of refusing a file with more than "
          "1 % such frames");
ABSL_FLAG(int, components, 0,
          "train: PCA components of the pose space (0: as many as keep 95 % of "
          "the variance)");
ABSL_FLAG(double, bounds_margin, 0.02,
          "train: widening of criterion II's learned bounds (box fractions)");
// track
ABSL_FLAG(std::string, model, "", "track: FILE.model from posestream train");
ABSL_FLAG(std::string, algorithm, "icpf",
          "track: icpf, condensation or apsopf");
ABSL_FLAG(int, particles, 500, "track: number of particles");
ABSL_FLAG(std::string, constraints, "both",
          "track: ICPF's criteria: both, limb, joint or none");
ABSL_FLAG(std::string, init, "auto",
          "track, replay: auto (from the first silhouette) or ground_truth "
          "(the first frame's true pose, for evaluation)");
ABSL_FLAG(int, max_frames, -1,
          "track: stop after this many video frames (all when < 0)");
ABSL_FLAG(double, heading_follows_travel, 0.5,
          "fraction of its angle to its own direction of travel by which each "
          "predicted particle's heading turns per frame (0..1; needs a model "
          "that learned the travel heading; 0: the paper's random walk)");
ABSL_FLAG(double, heading_travel_dead_zone_deg, 20,
          "disagreement between a particle's heading and its direction of "
          "travel (degrees) that --heading_follows_travel leaves alone");
ABSL_FLAG(int, observed_travel_window,
          posestream::core::SilhouetteTravel::Options{}.window_frames,
          "ICPF: frames over which the silhouette's foot point gives the "
          "walker's direction of travel (0: off)");
ABSL_FLAG(double, observed_travel_free_deg,
          posestream::core::ParticleFilter::Options{}.observed_travel_free_deg,
          "ICPF: disagreement between a particle's heading and the "
          "silhouette's travel (degrees) that costs nothing");
ABSL_FLAG(double, observed_travel_sigma_deg,
          posestream::core::ParticleFilter::Options{}.observed_travel_sigma_deg,
          "ICPF: the scale (degrees) of the cost of disagreeing beyond "
          "--observed_travel_free_deg");
ABSL_FLAG(double, observed_travel_turn_share,
          posestream::core::ParticleFilter::Options{}.observed_travel_turn_share,
          "ICPF: the share (0..1) of the particles more than "
          "--observed_travel_turn_beyond_deg off the silhouette's travel "
          "turned to it before each prediction");
ABSL_FLAG(double, observed_travel_turn_beyond_deg,
          posestream::core::ParticleFilter::Options{}
              .observed_travel_turn_beyond_deg,
          "ICPF: how far (degrees) a particle's heading must be off the "
          "silhouette's travel to be turned to it");
ABSL_FLAG(double, tilt_diffusion_scale, 1.0,
          "track: multiplies the spread of the body's tilts (drawn from their "
          "learned distribution each frame)");
ABSL_FLAG(double, diffusion_scale, 8.0,
          "track: multiplies the position's and the heading's dynamics "
          "sigmas");
ABSL_FLAG(double, pose_velocity_kept, kFilterDefaults.pose_velocity_kept,
          "track: the fraction of a pose coefficient's last change carried "
          "into the next frame (1: constant velocity, the paper's)");
ABSL_FLAG(double, pose_diffusion_scale, kFilterDefaults.pose_diffusion_scale,
          "track: multiplies the pose coefficients' dynamics sigmas");
ABSL_FLAG(double, likelihood_a, 40, "track: weight a of E_sil");
ABSL_FLAG(double, likelihood_b, 0.5, "track: weight b of E_edge (per px)");
ABSL_FLAG(std::string, outline, "tangents",
          "track: how a rendered body part's outline is found: rings (the "
          "hull of two projected rings of --ring_points points) or tangents "
          "(the lines touching both end sections' ellipses)");
ABSL_FLAG(double, tangent_widen, 1.05,
          "track: with --outline tangents, draw the body's cross-sections "
          "this many times the model's (0.5..2)");
ABSL_FLAG(int, ring_points, 8,
          "track: points on each end cross-section of a rendered body part "
          "(4..64; fewer is cheaper and coarser)");
ABSL_FLAG(double, limb_outside_share, 0,
          "track: share of criterion I's limb points that may miss the "
          "silhouette (0: all must be inside, as in the paper)");
ABSL_FLAG(double, min_survivors_tracking, 0.5,
          "track: while the track is TRACKING, ICPF re-draws only "
          "until this share of the particles passes the criteria (the lower "
          "of this and --min_survivors)");
ABSL_FLAG(int, particles_while_tracking, 0,
          "track: at most this many particles while the track is TRACKING, "
          "all of --particles while LOST or REACQUIRING (0: --particles in "
          "every state)");
ABSL_FLAG(double, reseed_fraction, 0.3,
          "track: share of the particles re-seeded from the silhouette in "
          "each frame the track is LOST (0: no re-acquisition)");
ABSL_FLAG(int, smoothing_lag, 0,
          "track, replay, load: answer frame t after frame t+K has been "
          "tracked, smoothed over the particles' ancestry (K frames of "
          "latency; 0: at once; replay and load keep at least K+1 frames in "
          "flight)");
ABSL_FLAG(std::string, smoothing_method, "ancestry",
          "track: ancestry (the current weights down the resampling lineage) "
          "or backward (forward filtering, backward smoothing: N^2 per frame)");
ABSL_FLAG(bool, smoothing_average, true,
          "track: with --smoothing_lag K, answer the mean of the smoothed "
          "poses (about the pelvis) of the K frames either side (false: the "
          "frame's own smoothed pose)");
ABSL_FLAG(double, lost_below, kVerdict.lost_below,
          "track: the answers' verdict: confidence under which a frame "
          "counts as bad (LOST after --frames_to_lose in a row; the filter's "
          "re-seeding follows a slower monitor of its own)");
ABSL_FLAG(double, good_above, kVerdict.good_above,
          "track: confidence at which a frame counts as good (TRACKING after "
          "--frames_to_trust in a row)");
ABSL_FLAG(int, frames_to_lose, kVerdict.frames_to_lose,
          "track: bad frames in a row that lose the track (TRACKING -> LOST)");
ABSL_FLAG(int, frames_to_trust, kVerdict.frames_to_trust,
          "track: good frames in a row that end a loss (REACQUIRING -> "
          "TRACKING)");
ABSL_FLAG(double, training_pose_radius, kFilterDefaults.training_pose_radius,
          "track: ICPF prunes a pose further than this from every training "
          "pose, in the model's whitened coefficients (0: off)");
ABSL_FLAG(double, limb_length_tolerance, kFilterDefaults.limb_length_tolerance,
          "track: ICPF prunes a pose whose thigh, shin, upper arm or forearm "
          "differs from the model's length by more than this fraction (0: "
          "off)");
ABSL_FLAG(double, pelvis_offset_margin, 1.25,
          "track: ICPF prunes a pose whose pelvis stands further off the "
          "segment between its ankles than this multiple of the farthest of "
          "the training poses (0: off)");
ABSL_FLAG(double, ground_slack_mm, 500,
          "track: how far (mm) beyond the silhouette's foot point on the "
          "floor the pelvis may be (ICPF's ground bound)");
ABSL_FLAG(
    double, min_survivors, 0.8,
    "track: ICPF re-draws while fewer than this fraction of particles pass");
ABSL_FLAG(bool, adaptive_particles,
          posestream::core::ParticleFilter::Options().adaptive.enabled,
          "track, replay: adapt the particle count to the posterior's spread "
          "(KLD-sampling), at most --particles");
ABSL_FLAG(int, min_particles,
          posestream::core::ParticleFilter::Options().adaptive.min_particles,
          "track, replay: the adaptive count's floor");
ABSL_FLAG(double, kld_epsilon,
          posestream::core::ParticleFilter::Options().adaptive.epsilon,
          "track: KLD-sampling's bound on the KL distance");
ABSL_FLAG(double, kld_root_bin_mm,
          posestream::core::ParticleFilter::Options().adaptive.root_bin_mm,
          "track: KLD-sampling's bin on the floor position (mm)");
ABSL_FLAG(double, kld_heading_bin_rad,
          posestream::core::ParticleFilter::Options().adaptive.heading_bin_rad,
          "track: KLD-sampling's bin on the heading (rad)");
ABSL_FLAG(double, kld_g_bin_fraction,
          posestream::core::ParticleFilter::Options().adaptive.g_bin_fraction,
          "track: KLD-sampling's bin on each PCA coefficient, as a fraction of "
          "its bound (0: not binned)");
ABSL_FLAG(double, fallback_below, 0.05,
          "track: ICPF weighs a frame without criteria I and II when fewer "
          "than this share of the particles pass them");
ABSL_FLAG(int, max_extra_rounds, 8,
          "track: at most this many ICPF re-draw rounds per frame");
// replay / load
ABSL_FLAG(std::string, server, "localhost:50051",
          "replay, load: the posestream-server address");
ABSL_FLAG(std::string, rate, "max",
          "replay, load: frames per second per session, or max");
ABSL_FLAG(std::string, tls_ca, "",
          "replay, load, health: PEM roots that verify the server (TLS)");
ABSL_FLAG(std::string, tls_cert, "",
          "replay, load, health: PEM client certificate (mutual TLS)");
ABSL_FLAG(std::string, tls_key, "", "replay, load, health: its private key");
ABSL_FLAG(std::string, tls_server_name, "",
          "replay, load, health: name expected in the server's certificate");
ABSL_FLAG(std::string, auth_token_file, "",
          "replay, load, health: file whose first line is the bearer token");
ABSL_FLAG(int, window, 4, "replay, load: frames in flight per session");
ABSL_FLAG(int, sessions, 4, "load: concurrent sessions");
ABSL_FLAG(std::string, json, "", "load: the summary file");
ABSL_FLAG(std::string, latency_csv, "",
          "load: optional file with one row per answer (session, frame, sent "
          "s, latency ms)");
ABSL_FLAG(int, threads, 1,
          "track: threads evaluating each frame's particles; above 1 the next "
          "frame's evidence is also made beside the filter (results do not "
          "depend on it)");
ABSL_FLAG(double, render_scale, 0.25,
          "track: scale at which the body model is rendered");
ABSL_FLAG(double, max_solid_share, 0.4,
          "track: a part of the silhouette into which a square of this share "
          "of the person's height fits is an object touching the person, and "
          "is cut away (0: off)");

namespace {

constexpr char kUsage[] =
    "posestream COMMAND [flags]\n"
    "commands:\n"
    "  synth    --out DIR [--seed N] [--frames N] [--cameras C1,C2,C3]   write "
    "a HumanEva-style dataset\n"
    "           [--suite standard|hard]  hard: cuts, camouflage, occluder, "
    "exit, varied and CMU walks\n"
    "  project  --calibration CAL --joints CSV --out CSV2D               "
    "project poses to pixels\n"
    "  overlay  --video AVI --calibration CAL --poses CSV[,CSV] --out "
    "DIR|FILE.avi [--range A:B] [--every N]\n"
    "  train    --ground_truth CSV[,CSV] [--dataset ROOT --subject S1 "
    "--cameras C1,C2,C3] --out FILE.model\n"
    "  track    --dataset ROOT --subject S1 --action Walking --trial 1 "
    "--camera C1 --model FILE.model\n"
    "           --algorithm icpf|condensation|apsopf [--particles 500] [--seed "
    "S] [--constraints both|limb|joint|none]\n"
    "           [--init ground_truth|auto] --out DIR\n"
    "  replay   --server HOST:PORT --dataset ROOT --camera C1 --model NAME "
    "[--rate 60|max] [--frames A:B] --out DIR\n"
    "  load     --server HOST:PORT --dataset ROOT --camera C1 --model NAME "
    "--sessions N --frames M [--rate R|max]\n"
    "           --json FILE [--latency_csv FILE]\n"
    "  health   --server HOST:PORT                                          "
    "exit 0 when the server is SERVING\n";

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "posestream: %s\n",
               std::string(status.message()).c_str());
  return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

int RunHardSynth() {
  int frames = 400;
  if (!absl::GetFlag(FLAGS_frames).empty() &&
      !absl::SimpleAtoi(absl::GetFlag(FLAGS_frames), &frames)) {
    return Fail(absl::InvalidArgumentError("synth: --frames must be a number"));
  }
  posestream::core::HardSuiteOptions o =
      posestream::core::HardSuiteOptions::ForFrames(frames);
  o.out_dir = absl::GetFlag(FLAGS_out);
  o.seed = absl::GetFlag(FLAGS_seed);
  o.train_frames = absl::GetFlag(FLAGS_train_frames);
  o.background_frames = absl::GetFlag(FLAGS_background_frames);
  o.cameras =
      absl::StrSplit(absl::GetFlag(FLAGS_cameras), ',', absl::SkipEmpty());
  o.training_videos = absl::GetFlag(FLAGS_training_videos);
  o.cmu_asf = absl::GetFlag(FLAGS_cmu_asf);
  o.cmu_amc = absl::GetFlag(FLAGS_cmu_amc);
  if (o.cmu_asf == "none") {
    o.cmu_asf.clear();
    o.cmu_amc.clear();
  } else {
    if (o.cmu_asf.empty()) o.cmu_asf = posestream::core::DefaultCmuAsf();
    if (o.cmu_amc.empty()) o.cmu_amc = posestream::core::DefaultCmuAmc();
  }
  const absl::Time start = absl::Now();
  const absl::Status s =
      posestream::core::GenerateHardDataset(o, [&](const std::string& path) {
        std::fprintf(stderr, "[%6.1f s] wrote %s\n",
                     absl::ToDoubleSeconds(absl::Now() - start), path.c_str());
      });
  if (!s.ok()) return Fail(s);
  std::printf("hard suite written to %s in %.1f s\n", o.out_dir.c_str(),
              absl::ToDoubleSeconds(absl::Now() - start));
  return 0;
}

int RunSynth() {
  const std::string suite = absl::GetFlag(FLAGS_suite);
  if (suite == "hard") return RunHardSynth();
  if (suite != "standard") {
    return Fail(absl::InvalidArgumentError(absl::StrCat(
        "synth: --suite must be standard or hard, got '", suite, "'")));
  }
  posestream::core::SynthOptions o;
  o.out_dir = absl::GetFlag(FLAGS_out);
  o.seed = absl::GetFlag(FLAGS_seed);
  if (!absl::GetFlag(FLAGS_frames).empty() &&
      !absl::SimpleAtoi(absl::GetFlag(FLAGS_frames), &o.frames)) {
    return Fail(absl::InvalidArgumentError("synth: --frames must be a number"));
  }
  o.train_frames = absl::GetFlag(FLAGS_train_frames);
  o.background_frames = absl::GetFlag(FLAGS_background_frames);
  o.cameras =
      absl::StrSplit(absl::GetFlag(FLAGS_cameras), ',', absl::SkipEmpty());
  o.training_videos = absl::GetFlag(FLAGS_training_videos);
  const absl::Time start = absl::Now();
  const absl::Status s =
      posestream::core::GenerateDataset(o, [&](const std::string& path) {
        std::fprintf(stderr, "[%6.1f s] wrote %s\n",
                     absl::ToDoubleSeconds(absl::Now() - start), path.c_str());
      });
  if (!s.ok()) return Fail(s);
  std::printf("dataset written to %s in %.1f s\n", o.out_dir.c_str(),
              absl::ToDoubleSeconds(absl::Now() - start));
  return 0;
}

int RunProject() {
  const std::string cal = absl::GetFlag(FLAGS_calibration),
                    joints = absl::GetFlag(FLAGS_joints),
                    out = absl::GetFlag(FLAGS_out);
  if (cal.empty() || joints.empty() || out.empty()) {
    return Fail(absl::InvalidArgumentError(
        "project: --calibration, --joints and --out are required"));
  }
  if (absl::Status s = posestream::client::ProjectPoseFile(cal, joints, out);
      !s.ok())
    return Fail(s);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int RunOverlay() {
  posestream::client::OverlayOptions o;
  o.video = absl::GetFlag(FLAGS_video);
  o.calibration = absl::GetFlag(FLAGS_calibration);
  o.poses = absl::GetFlag(FLAGS_poses);
  o.out = absl::GetFlag(FLAGS_out);
  o.every = absl::GetFlag(FLAGS_every);
  const std::string range = absl::GetFlag(FLAGS_range);
  if (!range.empty()) {
    const std::vector<std::string> parts = absl::StrSplit(range, ':');
    if (parts.size() != 2 ||
        (!parts[0].empty() && !absl::SimpleAtoi(parts[0], &o.first_frame)) ||
        (!parts[1].empty() && !absl::SimpleAtoi(parts[1], &o.last_frame))) {
      return Fail(absl::InvalidArgumentError(
          absl::StrCat("overlay: --range must be A:B, got '", range, "'")));
    }
  }
  int64_t written = 0;
  if (absl::Status s = posestream::client::RenderOverlay(o, &written); !s.ok())
    return Fail(s);
  std::printf("wrote %lld frames to %s\n", static_cast<long long>(written),
              o.out.c_str());
  return 0;
}

int RunTrainCommand() {
  posestream::client::TrainCommandOptions o;
  o.ground_truth = absl::GetFlag(FLAGS_ground_truth);
  o.dataset = absl::GetFlag(FLAGS_dataset);
  o.subject = absl::GetFlag(FLAGS_subject);
  o.action = absl::GetFlag(FLAGS_action);
  o.trial = absl::GetFlag(FLAGS_trial) >= 0 ? absl::GetFlag(FLAGS_trial) : 3;
  if (!o.dataset.empty())
    o.cameras =
        absl::StrSplit(absl::GetFlag(FLAGS_cameras), ',', absl::SkipEmpty());
  o.out = absl::GetFlag(FLAGS_out);
  o.bounds_margin = absl::GetFlag(FLAGS_bounds_margin);
  o.components = absl::GetFlag(FLAGS_components);
  o.repair = absl::GetFlag(FLAGS_repair);
  if (absl::Status s = posestream::client::RunTrain(o); !s.ok()) return Fail(s);
  return 0;
}

int RunTrackCommand() {
  posestream::client::TrackCommandOptions o;
  o.dataset = absl::GetFlag(FLAGS_dataset);
  o.subject = absl::GetFlag(FLAGS_subject);
  o.action = absl::GetFlag(FLAGS_action);
  o.trial = absl::GetFlag(FLAGS_trial) >= 0 ? absl::GetFlag(FLAGS_trial) : 1;
  o.camera = absl::GetFlag(FLAGS_camera);
  o.model = absl::GetFlag(FLAGS_model);
  o.constraints = absl::GetFlag(FLAGS_constraints);
  o.init = absl::GetFlag(FLAGS_init);
  o.out = absl::GetFlag(FLAGS_out);
  o.max_frames = absl::GetFlag(FLAGS_max_frames);
  absl::StatusOr<posestream::core::Algorithm> algorithm =
      posestream::core::ParseAlgorithm(absl::GetFlag(FLAGS_algorithm));
  if (!algorithm.ok()) return Fail(algorithm.status());
  o.filter.algorithm = *algorithm;
  o.filter.num_particles = absl::GetFlag(FLAGS_particles);
  o.filter.seed = absl::GetFlag(FLAGS_seed);
  o.filter.diffusion_scale = absl::GetFlag(FLAGS_diffusion_scale);
  o.filter.pose_velocity_kept = absl::GetFlag(FLAGS_pose_velocity_kept);
  o.filter.pose_diffusion_scale = absl::GetFlag(FLAGS_pose_diffusion_scale);
  o.filter.tilt_diffusion_scale = absl::GetFlag(FLAGS_tilt_diffusion_scale);
  o.filter.heading_follows_travel = absl::GetFlag(FLAGS_heading_follows_travel);
  o.filter.heading_travel_dead_zone_deg =
      absl::GetFlag(FLAGS_heading_travel_dead_zone_deg);
  o.filter.observed_travel.window_frames =
      absl::GetFlag(FLAGS_observed_travel_window);
  o.filter.observed_travel_free_deg =
      absl::GetFlag(FLAGS_observed_travel_free_deg);
  o.filter.observed_travel_sigma_deg =
      absl::GetFlag(FLAGS_observed_travel_sigma_deg);
  o.filter.observed_travel_turn_share =
      absl::GetFlag(FLAGS_observed_travel_turn_share);
  o.filter.observed_travel_turn_beyond_deg =
      absl::GetFlag(FLAGS_observed_travel_turn_beyond_deg);
  o.filter.min_survivors_fraction = absl::GetFlag(FLAGS_min_survivors);
  o.filter.max_extra_rounds = absl::GetFlag(FLAGS_max_extra_rounds);
  o.filter.fallback_below_fraction = absl::GetFlag(FLAGS_fallback_below);
  o.filter.threads = absl::GetFlag(FLAGS_threads);
  o.filter.likelihood.a = absl::GetFlag(FLAGS_likelihood_a);
  o.filter.likelihood.b = absl::GetFlag(FLAGS_likelihood_b);
  o.filter.likelihood.ring_points = absl::GetFlag(FLAGS_ring_points);
  o.filter.likelihood.tangent_widen = absl::GetFlag(FLAGS_tangent_widen);
  const std::string outline = absl::GetFlag(FLAGS_outline);
  if (outline != "rings" && outline != "tangents") {
    return Fail(absl::InvalidArgumentError(absl::StrCat(
        "track: --outline must be rings or tangents, got '", outline, "'")));
  }
  o.filter.likelihood.outline =
      outline == "tangents" ? posestream::core::BodyRenderer::Outline::kTangents
                            : posestream::core::BodyRenderer::Outline::kRings;
  o.filter.likelihood.limb_outside_share =
      absl::GetFlag(FLAGS_limb_outside_share);
  o.filter.ground_slack_mm = absl::GetFlag(FLAGS_ground_slack_mm);
  o.filter.pelvis_offset_margin = absl::GetFlag(FLAGS_pelvis_offset_margin);
  o.filter.limb_length_tolerance = absl::GetFlag(FLAGS_limb_length_tolerance);
  o.filter.training_pose_radius = absl::GetFlag(FLAGS_training_pose_radius);
  o.filter.adaptive.enabled = absl::GetFlag(FLAGS_adaptive_particles);
  o.filter.adaptive.min_particles = absl::GetFlag(FLAGS_min_particles);
  o.filter.adaptive.epsilon = absl::GetFlag(FLAGS_kld_epsilon);
  o.filter.adaptive.root_bin_mm = absl::GetFlag(FLAGS_kld_root_bin_mm);
  o.filter.adaptive.heading_bin_rad = absl::GetFlag(FLAGS_kld_heading_bin_rad);
  o.filter.adaptive.g_bin_fraction = absl::GetFlag(FLAGS_kld_g_bin_fraction);
  o.reseed_fraction = absl::GetFlag(FLAGS_reseed_fraction);
  o.min_survivors_tracking = absl::GetFlag(FLAGS_min_survivors_tracking);
  o.particles_while_tracking = absl::GetFlag(FLAGS_particles_while_tracking);
  o.smoothing_lag = absl::GetFlag(FLAGS_smoothing_lag);
  o.smoothing_method = absl::GetFlag(FLAGS_smoothing_method);
  o.smoothing_average = absl::GetFlag(FLAGS_smoothing_average);
  o.monitor.lost_below = absl::GetFlag(FLAGS_lost_below);
  o.monitor.good_above = absl::GetFlag(FLAGS_good_above);
  o.monitor.frames_to_lose = absl::GetFlag(FLAGS_frames_to_lose);
  o.monitor.frames_to_trust = absl::GetFlag(FLAGS_frames_to_trust);
  o.evidence.render_scale = absl::GetFlag(FLAGS_render_scale);
  o.evidence.background.max_solid_share = absl::GetFlag(FLAGS_max_solid_share);
  if (absl::Status s = posestream::client::RunTrack(o); !s.ok()) return Fail(s);
  return 0;
}

posestream::client::ClientSecurity SecurityFromFlags() {
  posestream::client::ClientSecurity s;
  s.tls_ca_file = absl::GetFlag(FLAGS_tls_ca);
  s.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
  s.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  s.tls_server_name = absl::GetFlag(FLAGS_tls_server_name);
  s.auth_token_file = absl::GetFlag(FLAGS_auth_token_file);
  return s;
}

absl::Status ReadSource(posestream::client::ReplaySource* s) {
  s->server = absl::GetFlag(FLAGS_server);
  s->security = SecurityFromFlags();
  s->dataset = absl::GetFlag(FLAGS_dataset);
  s->subject = absl::GetFlag(FLAGS_subject);
  s->action = absl::GetFlag(FLAGS_action);
  s->trial = absl::GetFlag(FLAGS_trial) >= 0 ? absl::GetFlag(FLAGS_trial) : 1;
  s->camera = absl::GetFlag(FLAGS_camera);
  s->model = absl::GetFlag(FLAGS_model);
  s->window = absl::GetFlag(FLAGS_window);
  s->init = absl::GetFlag(FLAGS_init);
  const std::string rate = absl::GetFlag(FLAGS_rate);
  if (rate != "max" &&
      (!absl::SimpleAtod(rate, &s->rate_fps) || s->rate_fps <= 0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--rate must be a positive number or max, got '", rate, "'"));
  }
  absl::StatusOr<posestream::core::Algorithm> algorithm =
      posestream::core::ParseAlgorithm(absl::GetFlag(FLAGS_algorithm));
  if (!algorithm.ok()) return algorithm.status();
  s->tracker.set_algorithm(posestream::wire::AlgorithmToProto(*algorithm));
  s->tracker.set_num_particles(absl::GetFlag(FLAGS_particles));
  s->tracker.set_seed(absl::GetFlag(FLAGS_seed));
  s->tracker.set_fixed_particle_count(!absl::GetFlag(FLAGS_adaptive_particles));
  s->tracker.set_min_particles(absl::GetFlag(FLAGS_min_particles));
  s->tracker.set_smoothing_lag(absl::GetFlag(FLAGS_smoothing_lag));
  if (absl::GetFlag(FLAGS_window) < 1)
    return absl::InvalidArgumentError("--window must be at least 1");
  return absl::OkStatus();
}

int RunReplayCommand() {
  posestream::client::ReplayOptions o;
  if (absl::Status s = ReadSource(&o.source); !s.ok()) return Fail(s);
  const std::string range = absl::GetFlag(FLAGS_frames);
  if (!range.empty()) {
    const std::vector<std::string> parts = absl::StrSplit(range, ':');
    if (parts.size() != 2 ||
        (!parts[0].empty() &&
         !absl::SimpleAtoi(parts[0], &o.source.first_frame)) ||
        (!parts[1].empty() &&
         !absl::SimpleAtoi(parts[1], &o.source.last_frame))) {
      return Fail(absl::InvalidArgumentError(
          absl::StrCat("replay: --frames must be A:B, got '", range, "'")));
    }
  }
  o.out = absl::GetFlag(FLAGS_out);
  if (absl::Status s = posestream::client::RunReplay(o); !s.ok())
    return Fail(s);
  return 0;
}

int RunLoadCommand() {
  posestream::client::LoadOptions o;
  if (absl::Status s = ReadSource(&o.source); !s.ok()) return Fail(s);
  o.sessions = absl::GetFlag(FLAGS_sessions);
  if (!absl::GetFlag(FLAGS_frames).empty() &&
      !absl::SimpleAtoi(absl::GetFlag(FLAGS_frames), &o.frames)) {
    return Fail(absl::InvalidArgumentError("load: --frames must be a number"));
  }
  o.json = absl::GetFlag(FLAGS_json);
  o.latency_csv = absl::GetFlag(FLAGS_latency_csv);
  if (absl::Status s = posestream::client::RunLoad(o); !s.ok()) return Fail(s);
  return 0;
}

int RunHealth() {
  absl::StatusOr<bool> serving = posestream::client::CheckServing(
      absl::GetFlag(FLAGS_server), SecurityFromFlags(),
      std::chrono::milliseconds(3000));
  if (!serving.ok()) return Fail(serving.status());
  std::printf("%s\n", *serving ? "SERVING" : "NOT_SERVING");
  return *serving ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(kUsage);
  posestream::core::RunLibrariesOnCallerThreads();
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  if (args.size() != 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string command = args[1];
  if (command == "synth") return RunSynth();
  if (command == "project") return RunProject();
  if (command == "overlay") return RunOverlay();
  if (command == "train") return RunTrainCommand();
  if (command == "track") return RunTrackCommand();
  if (command == "replay") return RunReplayCommand();
  if (command == "load") return RunLoadCommand();
  if (command == "health") return RunHealth();
  std::fprintf(stderr, "posestream: unknown command '%s'\n%s", command.c_str(),
               kUsage);
  return 2;
}
