#include "core/tracking/particle_filter.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/formats/humaneva.h"
#include "core/synth/synth_motion.h"
#include "core/tracking/metrics.h"

namespace posestream::core {
namespace {

const std::string kDataset = POSESTREAM_TEST_DATASET;

struct Fixture {
  MotionModel model;
  std::optional<Camera> camera;
  std::vector<cv::Mat> frames;
  PoseSequence truth;
  std::unique_ptr<EvidenceExtractor> extractor;
};

// The generated test dataset's C1 video and a model trained on its Walking_3
// motion.
const Fixture& Data() {
  static const Fixture* data = [] {
    auto* f = new Fixture;
    f->model = *TrainMotionModel(
        {*ReadPoseCsv(MotionPath(kDataset, "S1", "Walking", 3))});
    f->model.shape = BodyShape::ForHeight(1750);
    for (PartShape& p :
         f->model.shape.parts) {  // the training command's fitted width for
                                  // this generator
      p.proximal_width *= 1.2;
      p.distal_width *= 1.2;
      p.proximal_depth *= 1.2;
      p.distal_depth *= 1.2;
    }
    const TrialData trial =
        *ReadTrial(kDataset, TrialId{"S1", "Walking", 1, "C1"});
    f->camera = *Camera::Create(trial.calibration);
    f->frames = *ReadVideoFrames(trial.video_path, -1);
    f->truth = *trial.ground_truth;
    f->extractor = *EvidenceExtractor::Create(
        {}, *ReadVideoFrames(trial.background_path, -1));
    return f;
  }();
  return *data;
}

std::vector<Estimate> RunFilter(ParticleFilter::Options o, int frames) {
  const Fixture& d = Data();
  auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
  std::vector<Estimate> out;
  for (int f = 0; f < frames; ++f) {
    const ImageEvidence e = *d.extractor->Extract(d.frames[f]);
    if (f == 0) {
      EXPECT_TRUE(filter->InitFromJoints(d.truth.poses[0]).ok());
    }
    out.push_back(filter->Step(e, f == 0 ? 0 : 1));
  }
  return out;
}

TEST(ParticleFilterTest, SameSeedSameEstimatesOtherSeedOthers) {
  ParticleFilter::Options o;
  o.num_particles = 100;
  const auto a = RunFilter(o, 12), b = RunFilter(o, 12);
  o.seed = 2;
  const auto c = RunFilter(o, 12);
  for (std::size_t f = 0; f < a.size(); ++f)
    EXPECT_TRUE(a[f].joints == b[f].joints) << f;
  EXPECT_FALSE(a.back().joints == c.back().joints);
}

TEST(ParticleFilterTest, ThreadsDoNotChangeTheEstimates) {
  ParticleFilter::Options one;
  one.num_particles = 120;
  ParticleFilter::Options two = one;
  two.threads = 2;
  const auto a = RunFilter(one, 10), b = RunFilter(two, 10);
  for (std::size_t f = 0; f < a.size(); ++f) {
    EXPECT_TRUE(a[f].joints == b[f].joints) << f;
  }
}

// The body's forward direction on the floor (rad): up (pelvis to thorax)
// across the hips.
double Facing(const Joints& j) {
  const Eigen::Vector3d up = j.col(kThorax) - j.col(kPelvis);
  const Eigen::Vector3d right = j.col(kRHip) - j.col(kLHip);
  const Eigen::Vector3d forward = up.cross(right);
  return std::atan2(forward.y(), forward.x());
}

// A track started facing backwards (the truth turned half round about the
// pelvis) turns round on the standard walk with the silhouette's travel, and
// the travel, 30-40 degrees off in some frames, must not pull the track off
// afterwards (turning every particle more than 30 degrees off it left one
// 22 degrees off). Without the cue the track stayed backwards (about 116
// degrees off) for 2 of tracker seeds 1-5 with the tangent outline and 1 of
// them with the rings, so only the cue is held to the bar. It is a bar on
// 12 seeds, because single seeds fail: seed 9 stays about 56 degrees off
// with or without the limb-length test, and with it seed 2 too (11 and 10
// of 12 turned round).
TEST(ParticleFilterTest, ABackwardStartTurnsRoundAndTheTravelLeavesItThere) {
  const Fixture& d = Data();
  Joints turned = d.truth.poses[0];
  const Eigen::Vector3d pelvis = turned.col(kPelvis);
  const Eigen::Matrix3d half_turn =
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  for (int j = 0; j < kNumJoints; ++j)
    turned.col(j) = half_turn * (turned.col(j) - pelvis) + pelvis;
  auto heading_error_deg = [&](int window, uint64_t seed) {
    ParticleFilter::Options o;
    o.seed = seed;
    o.num_particles = 200;
    o.observed_travel.window_frames = window;
    auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
    EXPECT_TRUE(filter->InitFromJoints(turned).ok());
    double error = 0;
    constexpr int kFrames = 60, kLast = 10;
    for (int f = 0; f < kFrames; ++f) {
      const Estimate est =
          filter->Step(*d.extractor->Extract(d.frames[f]), f == 0 ? 0 : 1);
      if (f >= kFrames - kLast) {
        const double off = std::remainder(
            Facing(est.joints) - Facing(d.truth.poses[f]), 2 * std::numbers::pi);
        error += std::abs(off) * 180 / std::numbers::pi / kLast;
      }
    }
    return error;
  };
  int turned_round = 0;
  std::string errors;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const double error = heading_error_deg(20, seed);
    turned_round += error < 12;
    absl::StrAppend(&errors, " ", static_cast<int>(std::round(error)));
  }
  EXPECT_GE(turned_round, 10)
      << "heading errors (deg) of seeds 1-12:" << errors;
}

TEST(ParticleFilterTest, CondensationIsIcpfWithoutTheCriteria) {
  ParticleFilter::Options icpf;
  icpf.num_particles = 100;
  icpf.limb_constraint = icpf.joint_constraint = false;
  icpf.pelvis_offset_margin = 0;  // the balance test too
  icpf.limb_length_tolerance = 0;          // and the limbs' lengths
  icpf.training_pose_radius = 0;           // and the training poses
  icpf.observed_travel.window_frames = 0;  // and the silhouette's travel
  ParticleFilter::Options condensation = icpf;
  condensation.algorithm = Algorithm::kCondensation;
  const auto a = RunFilter(icpf, 10), b = RunFilter(condensation, 10);
  for (std::size_t f = 0; f < a.size(); ++f) {
    EXPECT_TRUE(a[f].joints == b[f].joints) << f;
    EXPECT_EQ(a[f].particles_pruned, 0);
  }
}

TEST(ParticleFilterTest, CriteriaPruneAndReportRedraws) {
  ParticleFilter::Options o;
  o.num_particles = 200;
  const auto est = RunFilter(o, 20);
  int pruned = 0;
  for (const Estimate& e : est) {
    pruned += e.particles_pruned;
    EXPECT_LE(e.effective_sample_size, 200.0 + 1e-9);
    EXPECT_GE(e.effective_sample_size, 1.0 - 1e-9);
    EXPECT_LE(e.extra_rounds, o.max_extra_rounds);
  }
  EXPECT_GT(pruned, 0);
  EXPECT_EQ(est[0].particles_evaluated,
            200);  // frame 0: every particle sits on the true pose
}

// A session that trusts its track asks for fewer survivors: the re-draws stop
// once that share passes, so fewer particles are evaluated.
TEST(ParticleFilterTest, FewerSurvivorsWantedMeansFewerEvaluated) {
  const Fixture& d = Data();
  ParticleFilter::Options o;
  o.num_particles = 200;
  int evaluated[2] = {0, 0};
  for (const int k : {0, 1}) {
    auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
    if (k == 1) filter->SetMinSurvivorsFraction(0.4);
    for (int f = 0; f < 12; ++f) {
      const ImageEvidence e = *d.extractor->Extract(d.frames[f]);
      if (f == 0) {
        ASSERT_TRUE(filter->InitFromJoints(d.truth.poses[0]).ok());
      }
      const Estimate est = filter->Step(e, f == 0 ? 0 : 1);
      if (f == 0) continue;  // every particle sits on the true pose
      evaluated[k] += est.particles_evaluated;
      // Either enough passed, or the re-draws ran out.
      if (!est.criteria_fallback && est.extra_rounds < o.max_extra_rounds) {
        EXPECT_GE(est.particles_evaluated, k == 0 ? 160 : 80) << f;
      }
    }
  }
  EXPECT_LT(evaluated[1], evaluated[0]);
}

TEST(ParticleFilterTest, TracksTheGeneratedWalkWithinABound) {
  ParticleFilter::Options o;
  o.num_particles = 300;
  const Fixture& d = Data();
  const auto est = RunFilter(o, 150);
  MetricsAccumulator m;
  for (std::size_t f = 0; f < est.size(); ++f)
    m.Add(MeasureFrame(est[f].joints, d.truth.poses[f]));
  std::printf(
      "ICPF, 300 particles, 150 frames of C1: joint error %.1f mm, position "
      "error %.1f mm\n",
      m.JointError().mean, m.PositionError().mean);
  // A guard against a broken tracker, not the accuracy bars (those are measured
  // on the full videos in docs/RESULTS.md): a lost track is metres off; this
  // run measured 45.5 mm and 448 mm.
  EXPECT_LT(m.JointError().mean, 60);
  EXPECT_LT(m.PositionError().mean, 600);
  EXPECT_LE(m.LongestRunAbove(150), 30);
}

TEST(ParticleFilterTest, AutoInitialisationStartsNearTheTruth) {
  const Fixture& d = Data();
  ParticleFilter::Options o;
  o.num_particles = 300;
  auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
  const ImageEvidence e = *d.extractor->Extract(d.frames[0]);
  ASSERT_TRUE(filter->InitFromEvidence(e).ok());
  const Estimate first = filter->Step(e, 0);
  const FrameMeasures m = MeasureFrame(first.joints, d.truth.poses[0]);
  std::printf(
      "auto-initialisation: MPJPE %.1f mm, position %.1f mm, heading %.1f "
      "deg\n",
      m.mpjpe, m.position_error, m.rotation_error_deg[2]);
  EXPECT_LT(m.position_error, 400);
  ImageEvidence empty = e;
  empty.has_person = false;
  EXPECT_FALSE(filter->InitFromEvidence(empty).ok());
}

// A filter started 1.5 m away from the person (as after a cut) does not find
// them by its dynamics; re-seeded from the silhouette it does.
TEST(ParticleFilterTest, ReseedingFindsThePersonFromAWrongStart) {
  const Fixture& d = Data();
  auto run = [&](bool reseed) {
    ParticleFilter::Options o;
    o.num_particles = 150;
    auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
    Joints wrong = d.truth.poses[0];
    wrong.row(0).array() += 1500;  // world mm along x
    EXPECT_TRUE(filter->InitFromJoints(wrong).ok());
    double error = 0;
    int reseeded = 0;
    for (int f = 0; f < 12; ++f) {
      if (reseed) filter->RequestReseed(0.3);
      const Estimate est =
          filter->Step(*d.extractor->Extract(d.frames[f]), f == 0 ? 0 : 1);
      reseeded += est.particles_reseeded;
      error = MeasureFrame(est.joints, d.truth.poses[f]).position_error;
    }
    return std::make_pair(error, reseeded);
  };
  const auto [stuck, none] = run(false);
  const auto [found, reseeded] = run(true);
  EXPECT_EQ(none, 0);
  EXPECT_EQ(reseeded, 12 * 45);
  EXPECT_GT(stuck, 800) << "the dynamics alone found the person";
  EXPECT_LT(found, 300) << "re-seeding did not find the person";
}

// The silhouette search runs on the filter's threads: auto-initialisation and
// re-seeding give the same particles with 1 and 2 of them.
TEST(ParticleFilterTest, SilhouetteSearchDoesNotDependOnTheThreads) {
  const Fixture& d = Data();
  auto run = [&](int threads) {
    ParticleFilter::Options o;
    o.num_particles = 150;
    o.threads = threads;
    auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
    EXPECT_TRUE(filter->InitFromEvidence(*d.extractor->Extract(d.frames[0])).ok());
    std::vector<Joints> out;
    for (int f = 0; f < 6; ++f) {
      filter->RequestReseed(0.3);
      out.push_back(
          filter->Step(*d.extractor->Extract(d.frames[f]), f == 0 ? 0 : 1).joints);
    }
    return out;
  };
  const std::vector<Joints> one = run(1), two = run(2);
  for (std::size_t f = 0; f < one.size(); ++f)
    EXPECT_TRUE(one[f] == two[f]) << f;
}

// The silhouette's foot point bounds the pelvis's distance from the camera:
// particles beyond it are pruned, and none of the survivors stands there.
TEST(ParticleFilterTest, GroundBoundPrunesPositionsBehindTheFootPoint) {
  const Fixture& d = Data();
  const ImageEvidence e = *d.extractor->Extract(d.frames[0]);
  ASSERT_TRUE(e.has_person);
  auto pruned = [&](bool ground) {
    ParticleFilter::Options o;
    o.num_particles = 100;
    o.max_extra_rounds = 0;
    o.ground_constraint = ground;
    o.limb_constraint = o.joint_constraint = false;  // the bound alone
    auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
    Joints far = d.truth.poses[0];
    // 2 m further from the camera, along the view.
    Eigen::Vector2d away = far.col(0).head<2>() - d.camera->centre().head<2>();
    away = 2000 * away.normalized();
    for (int j = 0; j < kNumJoints; ++j) far.col(j).head<2>() += away;
    EXPECT_TRUE(filter->InitFromJoints(far).ok());
    return filter->Step(e, 0).particles_pruned;
  };
  EXPECT_EQ(pruned(false), 0);
  EXPECT_EQ(pruned(true), 100);
}

// Options with every one of ICPF's pruning tests off, 100 particles and no
// re-draws: a test turns on the one it is about.
ParticleFilter::Options NoPruningTests() {
  ParticleFilter::Options o;
  o.num_particles = 100;
  o.max_extra_rounds = 0;
  o.limb_constraint = o.joint_constraint = o.ground_constraint = false;
  o.pelvis_offset_margin = 0;
  o.limb_length_tolerance = 0;
  o.training_pose_radius = 0;
  return o;
}

// How many of the particles started on `pose` (world mm) the first weighing
// prunes.
int PrunedAtStart(const ParticleFilter::Options& o, const Joints& pose,
                  const ImageEvidence& e) {
  const Fixture& d = Data();
  auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
  EXPECT_TRUE(filter->InitFromJoints(pose).ok());
  return filter->Step(e, 0).particles_pruned;
}

// A pose whose pelvis stands 600 mm off its feet (the legs moved, the body
// left where it was) is pruned by the balance test alone; the true pose is
// not. With the margin at 0 neither is.
TEST(ParticleFilterTest, BalancePrunesAPelvisOffItsFeet) {
  const Fixture& d = Data();
  const ImageEvidence e = *d.extractor->Extract(d.frames[0]);
  ASSERT_GT(d.model.max_pelvis_offset_mm, 0);
  auto pruned = [&](double margin, bool off_feet) {
    ParticleFilter::Options o = NoPruningTests();
    o.pelvis_offset_margin = margin;
    Joints pose = d.truth.poses[0];
    if (off_feet) {
      for (const int j : {kLHip, kLKnee, kLAnkle, kRHip, kRKnee, kRAnkle})
        pose(0, j) += 600;
    }
    return PrunedAtStart(o, pose, e);
  };
  EXPECT_EQ(pruned(1.25, false), 0);
  EXPECT_EQ(pruned(1.25, true), 100);
  EXPECT_EQ(pruned(0, true), 0);
}

// A pose whose shins are half as long again as the model's is pruned by the
// limb test alone; the true pose is not. At 0 (off) neither is.
TEST(ParticleFilterTest, LimbLengthsPruneStretchedShins) {
  const Fixture& d = Data();
  const ImageEvidence e = *d.extractor->Extract(d.frames[0]);
  auto pruned = [&](double tolerance, bool stretched) {
    ParticleFilter::Options o = NoPruningTests();
    o.limb_length_tolerance = tolerance;
    Joints pose = d.truth.poses[0];
    if (stretched) {
      for (const auto& [knee, ankle] :
           {std::pair{kLKnee, kLAnkle}, std::pair{kRKnee, kRAnkle}})
        pose.col(ankle) += 0.5 * (pose.col(ankle) - pose.col(knee));
    }
    return PrunedAtStart(o, pose, e);
  };
  EXPECT_EQ(pruned(0.15, false), 0);
  EXPECT_EQ(pruned(0.15, true), 100);
  EXPECT_EQ(pruned(0, true), 0);
}

// A pose far from every training pose in the model's whitened space (here
// every coefficient at 0.9 of its box bound, a mix the walk never takes) is
// pruned by that test alone; a training pose is not. At 0 (off) neither is.
TEST(ParticleFilterTest, PosesFarFromTrainingArePruned) {
  const Fixture& d = Data();
  const ImageEvidence e = *d.extractor->Extract(d.frames[0]);
  const Eigen::VectorXd far = 0.9 * d.model.g_bound;
  const Eigen::VectorXd sd = d.model.eigenvalues.cwiseSqrt();
  double nearest = std::numeric_limits<double>::infinity();
  for (Eigen::Index s = 0; s < d.model.sample_g.cols(); ++s)
    nearest = std::min(
        nearest, (d.model.sample_g.col(s) - far).cwiseQuotient(sd).norm());
  ASSERT_GT(nearest, 2.0);  // the premise: far from every sample
  auto pruned = [&](double radius, const Eigen::VectorXd& coefficients) {
    ParticleFilter::Options o = NoPruningTests();
    o.training_pose_radius = radius;
    const LocalJoints local = d.model.Reconstruct(coefficients);
    Joints pose;
    pose.col(kPelvis) = d.truth.poses[0].col(kPelvis);
    for (int j = 1; j < kNumJoints; ++j)
      pose.col(j) = local.col(j - 1) + pose.col(kPelvis);
    return PrunedAtStart(o, pose, e);
  };
  EXPECT_EQ(pruned(1.5, d.model.sample_g.col(0)), 0);
  EXPECT_EQ(pruned(1.5, far), 100);
  EXPECT_EQ(pruned(0, far), 0);
}

// Below fallback_below_fraction of survivors the frame is weighed without
// criteria I and II: at 1, every frame that prunes anything falls back and
// evaluates every particle; at 0 (only when none pass) the walk never does.
TEST(ParticleFilterTest, TooFewSurvivorsFallBackToNoCriteria) {
  ParticleFilter::Options o;
  o.num_particles = 100;
  o.ground_constraint = false;  // the fallback keeps these two
  o.pelvis_offset_margin = 0;
  o.fallback_below_fraction = 1;
  int fell_back = 0;
  for (const Estimate& e : RunFilter(o, 12)) {
    EXPECT_EQ(e.criteria_fallback, e.particles_pruned > 0);
    if (e.criteria_fallback) {
      EXPECT_EQ(e.particles_evaluated, 100);
    }
    fell_back += e.criteria_fallback;
  }
  EXPECT_GT(fell_back, 0);
  o.fallback_below_fraction = 0;
  for (const Estimate& e : RunFilter(o, 12)) EXPECT_FALSE(e.criteria_fallback);
  o.fallback_below_fraction = 1.5;
  EXPECT_FALSE(ParticleFilter::Create(o, Data().model, *Data().camera, 0.25).ok());
}

// KLD-sampling: on a track started at the true pose the posterior is tight,
// so the count falls below the maximum (not below the floor); a re-seed asks
// for every particle again; the cap bounds it; a state of fewer particles is
// exported and restored exactly.
TEST(ParticleFilterTest, AdaptiveCountFollowsThePosteriorAndTheCap) {
  const Fixture& d = Data();
  ParticleFilter::Options o;
  o.num_particles = 400;
  o.adaptive.enabled = true;
  o.adaptive.min_particles = 60;
  o.adaptive.root_bin_mm = 200;
  o.adaptive.heading_bin_rad = 0.4;
  o.adaptive.g_bin_fraction = 0.5;
  auto filter = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
  ASSERT_TRUE(filter->InitFromJoints(d.truth.poses[0]).ok());
  std::vector<ImageEvidence> e;
  for (int f = 0; f < 14; ++f) e.push_back(*d.extractor->Extract(d.frames[f]));
  int fewest = o.num_particles;
  for (int f = 0; f < 8; ++f) {
    const Estimate est = filter->Step(e[f], f == 0 ? 0 : 1);
    EXPECT_EQ(est.particles_used, filter->particle_count());
    EXPECT_GE(est.particles_used, f == 0 ? 400 : 60);
    EXPECT_LE(est.particles_used, 400);
    fewest = std::min(fewest, est.particles_used);
  }
  EXPECT_LT(fewest, 400) << "a tight posterior kept every particle";
  // Exported with fewer particles, restored into a new filter: the same
  // (the silhouette's travel, which the weights read, comes along).
  const FilterState saved = filter->ExportState();
  EXPECT_FALSE(saved.observed_travel.points.empty());
  auto copy = *ParticleFilter::Create(o, d.model, *d.camera, 0.25);
  ASSERT_TRUE(copy->RestoreState(saved).ok());
  for (int f = 8; f < 11; ++f) {
    const Estimate a = filter->Step(e[f]), b = copy->Step(e[f]);
    EXPECT_TRUE(a.joints == b.joints) << f;
    EXPECT_EQ(a.particles_used, b.particles_used);
  }
  filter->RequestReseed(0.3);
  filter->Step(e[11]);
  EXPECT_EQ(filter->Step(e[12]).particles_used, 400);
  filter->SetParticleCap(50);  // below the adaptive floor: the cap wins
  EXPECT_EQ(filter->Step(e[13]).particles_used, 50);
  // Without adaptation the count never moves.
  o.adaptive.enabled = false;
  const auto fixed = RunFilter(o, 6);
  for (const Estimate& est : fixed) EXPECT_EQ(est.particles_used, 400);
}

TEST(ParticleFilterTest, SystematicResamplingCopiesInProportionToWeight) {
  Eigen::VectorXd w(5);
  w << 0.5, 0.0, 0.25, 0.2, 0.05;
  for (double u0 : {0.0, 0.05, 0.13, 0.1999}) {
    const std::vector<int> idx = SystematicResample(w, u0);
    ASSERT_EQ(idx.size(), 5u);
    std::array<int, 5> copies{};
    for (int i : idx) ++copies[i];
    for (int k = 0; k < 5; ++k) {
      EXPECT_GE(copies[k], std::floor(5 * w[k] - 1e-9)) << k << " at u0 " << u0;
      EXPECT_LE(copies[k], std::ceil(5 * w[k] + 1e-9)) << k << " at u0 " << u0;
    }
    EXPECT_EQ(copies[1], 0);  // a zero weight is never copied
    EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  }
  // Uniform weights copy every particle once.
  const std::vector<int> same =
      SystematicResample(Eigen::VectorXd::Constant(4, 0.25), 0.1);
  EXPECT_EQ(same, (std::vector<int>{0, 1, 2, 3}));
}

TEST(ParticleFilterTest, RefusesBadOptions) {
  ParticleFilter::Options o;
  o.num_particles = 0;
  EXPECT_FALSE(
      ParticleFilter::Create(o, Data().model, *Data().camera, 0.25).ok());
  // One option out of its range at a time; each must be refused.
  const std::vector<void (*)(ParticleFilter::Options*)> out_of_range = {
      [](ParticleFilter::Options* b) { b->diffusion_scale = -1; },
      [](ParticleFilter::Options* b) { b->pose_velocity_kept = 1.5; },
      [](ParticleFilter::Options* b) { b->pose_diffusion_scale = 0; },
      [](ParticleFilter::Options* b) { b->limb_length_tolerance = -0.1; },
      [](ParticleFilter::Options* b) { b->training_pose_radius = -1; },
  };
  for (std::size_t k = 0; k < out_of_range.size(); ++k) {
    o = {};
    out_of_range[k](&o);
    EXPECT_FALSE(
        ParticleFilter::Create(o, Data().model, *Data().camera, 0.25).ok())
        << "option " << k;
  }
  EXPECT_FALSE(ParseAlgorithm("kalman").ok());
  EXPECT_EQ(*ParseAlgorithm("apsopf"), Algorithm::kApsopf);
}

}  // namespace
}  // namespace posestream::core
