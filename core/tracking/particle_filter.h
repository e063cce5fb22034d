#ifndef POSESTREAM_CORE_TRACKING_PARTICLE_FILTER_H_
#define POSESTREAM_CORE_TRACKING_PARTICLE_FILTER_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/concurrency/thread_team.h"
#include "core/evidence/image_evidence.h"
#include "core/geometry/pose.h"
#include "core/support/random.h"
#include "core/tracking/fixed_lag_smoother.h"
#include "core/tracking/likelihood.h"
#include "core/tracking/motion_model.h"
#include "core/tracking/silhouette_travel.h"
#include "core/tracking/travel_heading.h"

namespace posestream::core {

enum class Algorithm { kIcpf, kCondensation, kApsopf };
absl::StatusOr<Algorithm> ParseAlgorithm(
    const std::string& name);  // icpf|condensation|apsopf
const char* AlgorithmName(Algorithm a);

// Systematic resampling: for normalised weights and an offset u0 in [0, 1/N),
// the index of the particle each of the N new particles copies. A particle of
// weight w is copied floor(N w) or ceil(N w) times.
std::vector<int> SystematicResample(const Eigen::VectorXd& weights, double u0);
// The same drawing `count` new particles (u0 in [0, 1/count)).
std::vector<int> SystematicResample(const Eigen::VectorXd& weights, int count,
                                    double u0);

// One frame's answer (DESIGN §4, Estimate).
struct Estimate {
  PoseState state;    // r (world mm), o (rad), p from the mean g (body mm)
  Eigen::VectorXd g;  // PCA coefficients of the estimate
  Joints joints;      // world mm
  double effective_sample_size = 0;
  int particles_evaluated = 0;  // bottom-layer evaluations
  int particles_pruned = 0;     // rejected by the criteria
  int extra_rounds = 0;         // re-draws because too few survived
  // Too few candidates survived (ParticleFilter::Options::
  // fallback_below_fraction): criteria I and II were skipped this frame.
  bool criteria_fallback = false;
  int particles_reseeded = 0;  // replaced by silhouette-driven hypotheses
  int particles_used = 0;      // this step's particle count (adaptive)
};

// The part of a filter that changes while it tracks: with the same options,
// model and camera, a filter restored from it continues exactly as the
// original would have.
struct FilterState {
  bool initialised = false;
  uint64_t steps_taken = 0;
  Rng::State rng;
  Eigen::MatrixXd particles;  // one column per particle
  Eigen::VectorXd weights;    // normalised
  // The next step's particle count (adaptive); 0: as many as now.
  int next_particles = 0;
  SilhouetteTravel::State observed_travel;
};

// ICPF, CONDENSATION and APSOPF behind one interface. The particles are one
// matrix, a column per particle: [r_x r_y r_z, r_x' r_y' (previous frame), o_x
// o_y o_z, g (d), g' (d)].
class ParticleFilter {
 public:
  struct Options {
    Algorithm algorithm = Algorithm::kIcpf;
    int num_particles = 500;
    uint64_t seed = 1;
    bool limb_constraint = true;   // criterion I (ICPF only)
    bool joint_constraint = true;  // criterion II (ICPF only)
    // The silhouette's foot point on the floor bounds how far from the camera
    // the pelvis may be (ICPF only): at most the foot point's distance plus
    // ground_slack_mm, horizontally. Without it a pose that fails the other
    // criteria (camouflage, occlusion) lets the position run away along the
    // camera ray. Only an upper bound: a hidden lower body raises the box's
    // bottom and moves the foot point away, never nearer.
    bool ground_constraint = true;
    double ground_slack_mm = 500;
    // A walker's pelvis stays over their feet: on the floor, within about
    // 10 cm of the segment between the ankles (PelvisOffsetFromFeet). ICPF
    // prunes a pose whose pelvis stands further off than this multiple of the
    // model's max_pelvis_offset_mm, before it is projected; the fallback
    // keeps the test. Without it the filter's estimates stood 50-90 mm off
    // their feet at the median, 100-400 mm in their worst frames, against
    // the truth's 30 (hard suite, tuning seed). 0 (or a model without the
    // bound) turns it off.
    double pelvis_offset_margin = 1.25;
    // A limb keeps its length, but a pose space of joint positions does not:
    // a mix of coefficients can stretch a shin by a third. ICPF prunes a
    // pose whose thigh, shin, upper arm or forearm differs from the model's
    // (the median over its training samples) by more than this fraction,
    // before its limbs are projected; the fallback drops the test with
    // criteria I and II. 0.15 lowered the tuning seed's standard walk from 23.4
    // to 20.3 mm (36 runs) and its varied walk from 103.0 to 93.2 mm (24 runs);
    // 0.1 pruned too much (27.0 mm), docs/TRACKER.md, session 22. 0 turns
    // it off.
    double limb_length_tolerance = 0.15;
    // A walker's pose is near one the model was trained on. ICPF prunes a
    // pose whose coefficients are further than this from every training
    // sample's, in the model's whitened space (each coefficient over its
    // standard deviation, sqrt(lambda)), after the limb test. The box bound
    // on each coefficient alone allows mixes that no walker takes. 1.5
    // lowered the tuning seed's CMU walk from 103.0 to 94.6 mm and the check
    // seed's varied walk from 92.3 to 82.1 mm (the other two within 1.6 mm;
    // the standard walk 20.2 -> 20.3 mm), docs/TRACKER.md, session 22. 0
    // turns it off.
    double training_pose_radius = 1.5;
    // Re-drawing from the prediction while the criteria leave fewer than
    // min_survivors_fraction * N (the paper's closing remark): with few
    // survivors the posterior collapses and the track drifts (0.1 lost C1 and
    // C2 of the tuning seed).
    double min_survivors_fraction = 0.8;
    int max_extra_rounds = 8;
    // When fewer than this share of N pass even after the re-draws, the
    // frame is weighed without criteria I and II, as when none pass: a
    // posterior of a handful of particles collapses onto one of them. On the
    // hard events 12-17 % of the frames had fewer than 50 of 500 evaluated;
    // 0.05 recovered 23, 22 and 23 of 24 events within 30 frames on dataset
    // seeds 1, 3 and 4 (17, 16 and 22 with 0: only when none pass).
    double fallback_below_fraction = 0.05;
    // Multiplies the dynamics sigmas of the position and the heading. The
    // sigmas learned from smooth motion capture are the motion's own
    // accelerations; a filter needs more spread than that to correct its
    // errors (1 lost the track on the tuning seed, 8 did not).
    double diffusion_scale = 8.0;
    // The pose coefficients' dynamics: g_t = g + keep (g - g_prev) +
    // pose_diffusion_scale sigma_g N(0, 1), with keep = pose_velocity_kept.
    // At 1 and 8 (the paper's constant velocity, the scale of the rest) a
    // change of pose went on until the bounds stopped it, and the legs
    // often swung the wrong way; half the velocity and twice the spread
    // lowered the tuning seed's varied walk from 93.2 to 71.9 mm and the CMU
    // walk from 113.5 to 103.0 mm (24 tracker seeds; 88.4 / 99.2 with the
    // velocity halved alone), and the standard walk stayed at 20.2 mm
    // (docs/TRACKER.md, session 22).
    double pose_velocity_kept = 0.5;
    double pose_diffusion_scale = 16.0;
    // Multiplies the tilts' spread (ox, oy ~ N(mu, sigma^2), values rather
    // than changes, so diffusion_scale's reason does not apply). 8 drew tilts
    // of up to 70 degrees on a walk with a varying trunk lean (sigma 8.7
    // degrees); 1 lowered the tuning seed's joint error from 26.5 to 19.9 mm
    // (standard walk) and from 228 to 170 mm (varied walk), docs/TRACKER.md.
    double tilt_diffusion_scale = 1.0;
    // A walker faces where they go (the model's travel_heading_*, see
    // travel_heading.h): each prediction turns a particle's heading by this
    // fraction (0..1) of its angle to the particle's own direction of travel
    // beyond heading_travel_dead_zone_deg, less at speeds below the model's
    // typical one. Only with a model whose travel and heading agree (at
    // least kMinTravelAgreement); 0 keeps the paper's random walk. 0.5 with
    // 20 degrees lowered the varied walk's joint error by 8-20 % and the CMU
    // walk's by 1-22 % (dataset seeds 1, 3 and 4, 12 tracker seeds each);
    // without the dead zone the CMU walk of seed 3 lost 15 %
    // (docs/TRACKER.md, session 10).
    double heading_follows_travel = 0.5;
    double heading_travel_dead_zone_deg = 20;
    // The silhouette's own direction of travel (SilhouetteTravel; ICPF only,
    // with a model whose travel and heading agree). A particle whose heading
    // is more than observed_travel_free_deg off the heading it implies pays
    // 0.5 ((off - free) / observed_travel_sigma_deg)^2 in its cost, both in
    // the weights and in the re-seeding search; before the prediction, a
    // particle more than observed_travel_turn_beyond_deg off turns to it
    // (within about 10 degrees) with probability observed_travel_turn_share.
    // After a cut or from a lost track the filter otherwise keeps a heading
    // 60-180 degrees off, which the silhouette of a walker seen from the front
    // or the back cannot correct. Turning only beyond 90 degrees leaves a
    // good track alone: the travel itself is 30-40 degrees off in one frame
    // in five. On the hard events of dataset seeds 1 and 3 (9 tracker seeds
    // each) this recovered 62 -> 64 and 61 -> 68 of 72 events within 30
    // frames (docs/TRACKER.md, session 17). observed_travel.window_frames 0
    // turns it off.
    SilhouetteTravel::Options observed_travel;
    double observed_travel_free_deg = 30;
    double observed_travel_sigma_deg = 20;
    double observed_travel_turn_share = 0.3;
    double observed_travel_turn_beyond_deg = 90;
    static constexpr double kMinTravelAgreement = TravelPull::kMinAgreement;
    // APSOPF: annealed particle-swarm iterations per frame, and the swarm's
    // weights.
    int pso_iterations = 3;
    // Re-seeding after a loss (RequestReseed): the silhouette search tries
    // reseed_samples training poses at reseed_headings headings and 3 depths.
    int reseed_samples = 20;
    int reseed_headings = 8;
    double pso_inertia = 0.5, pso_cognitive = 1.2, pso_social = 1.2;
    // Threads for the particles of one step (prediction, criteria, re-draws
    // and the bottom layer). Results do not depend on it: every particle
    // draws from its own random stream. A server with several sessions leaves
    // it at 1 and shares its worker pool instead.
    int threads = 1;
    // Adaptive particle count by KLD-sampling (kld_sampling.h): after each
    // step, the predicted particles that passed the criteria are binned on a
    // grid over the root's floor position, the heading and the PCA
    // coefficients, and the next step uses as many particles as KLD-sampling
    // asks for that many occupied bins, between min_particles and
    // num_particles (then the maximum). A re-seed (after a loss) always asks
    // for the maximum.
    struct Adaptive {
      bool enabled = false;
      int min_particles = 100;
      double epsilon = 0.05;  // the KL bound
      double z = 2.326;       // upper quantile for delta = 0.01
      // The bins that saved the most without costing accuracy on the tuning
      // seed (docs/TRACKER.md, session 8: 469 particles on average).
      double root_bin_mm = 200;
      double heading_bin_rad = 0.4;
      // Of each component's bound (3 sqrt(lambda)); 0 leaves g unbinned.
      double g_bin_fraction = 0.5;
    } adaptive;
    Likelihood::Options likelihood;
    absl::Status Validate() const;
  };

  static absl::StatusOr<std::unique_ptr<ParticleFilter>> Create(
      const Options& options, const MotionModel& model, const Camera& camera,
      double render_scale);
  ~ParticleFilter();

  // Starts every particle at a known pose (world mm), with the model's typical
  // velocity along the body's heading.
  absl::Status InitFromJoints(const Joints& world_joints);
  // Starts from the first frame's silhouette alone: training poses are tried at
  // positions under the silhouette and at every heading, and the best ones seed
  // the particles.
  absl::Status InitFromEvidence(const ImageEvidence& evidence);
  bool initialised() const { return initialised_; }
  // Sensor resetting: the next Step replaces `fraction` (0..1) of the
  // particles, those the frame explains worst, by the best hypotheses of a
  // search under the silhouette (as InitFromEvidence searches), so that a
  // filter whose cloud sits on a wrong mode can find the person again. 0
  // (the default after every Step) replaces none.
  void RequestReseed(double fraction);
  // How many of the `threads` the next steps use (clamped to 1..threads); a
  // server lowers it while other sessions want the cores. Results do not
  // depend on it.
  void SetActiveThreads(int threads);
  // An upper bound on the particles of the next steps (clamped to
  // 1..num_particles), below which even the adaptive count stays: a server
  // sheds particles this way when it falls behind its frame budget.
  void SetParticleCap(int particles);
  // The share of the particles the next steps re-draw for (clamped to 0..1;
  // Options::min_survivors_fraction until set): a session asks for fewer while
  // its track is sure (SessionConfig::min_survivors_while_tracking).
  void SetMinSurvivorsFraction(double fraction);
  int particle_cap() const { return particle_cap_; }
  // The particle count of the current set.
  int particle_count() const { return static_cast<int>(particles_.cols()); }

  // Advances `steps` frames (a gap of k frames is k steps; 0 weighs the
  // particles where they are, for the frame a filter was initialised on) and
  // weighs against the last frame's evidence.
  Estimate Step(const ImageEvidence& evidence, int steps = 1);

  FilterState ExportState() const;
  // Refuses a state of more particles than num_particles, of another state
  // size, or with non-finite numbers.
  absl::Status RestoreState(const FilterState& state);

  // The estimate of the current particle set without stepping.
  Estimate CurrentEstimate() const;
  // The estimate (state and joints only) of any particle set in this filter's
  // layout with normalised weights: a smoother's view of a past frame.
  Estimate EstimateOf(const Eigen::MatrixXd& particles,
                      const Eigen::VectorXd& weights) const;
  // The particles and normalised weights after the last Step.
  const Eigen::MatrixXd& particles() const { return particles_; }
  const Eigen::VectorXd& weights() const { return weights_; }
  // For a smoother's ancestry: for each particle after the last Step, the
  // column of the particles before it that it descends from (its resampled
  // parent, or the parent a re-draw drew from), -1 for a re-seeded particle.
  const std::vector<int>& ancestors() const { return ancestors_; }
  // One prediction step as a Gaussian, for backward smoothing: pelvis x, y
  // and the coefficients at constant velocity, height and heading as random
  // walks (mm, rad; the scaled sigmas). Leaves out the tilts (drawn afresh),
  // the previous-frame rows (copies) and the clamps.
  LinearGaussianTransition SmoothingTransition() const;
  const Options& options() const { return options_; }
  const Likelihood& likelihood() const { return *likelihood_; }
  // Joints (world mm) of a state vector laid out as one particle column.
  Joints JointsOf(const Eigen::VectorXd& particle) const;

 private:
  ParticleFilter(const Options& options, const MotionModel& model,
                 std::unique_ptr<Likelihood> likelihood);
  int dims() const { return model_.dims(); }
  void Predict(Eigen::Ref<Eigen::VectorXd> particle, Rng* rng) const;
  // Resamples the current set into `count` particles.
  void Resample(int count);
  // The next step's particle count from this step's surviving predictions.
  int AdaptiveCount() const;
  // ICPF's criteria (true for the other algorithms). `joints` (world mm)
  // holds the particle's whole skeleton when it passes; when it fails, only
  // what was built before the failing test.
  bool PassesCriteria(const Eigen::VectorXd& particle,
                      const ImageEvidence& evidence, Joints* joints) const;
  // The ground constraint's limit for this frame's evidence (sets
  // ground_limit_mm_; infinite when the foot point is unknown).
  void SetGroundLimit(const ImageEvidence& evidence);
  bool WithinGroundLimit(const Eigen::VectorXd& particle) const;
  // max_pelvis_offset_mm holds (or is off).
  bool Balanced(const Joints& joints) const;
  // limb_length_tolerance holds for these joints (any frame; or is off).
  bool LimbLengthsHold(const Joints& joints) const;
  // Coefficients g lie within training_pose_radius of a training sample (or
  // the test is off).
  bool NearATrainingPose(const Eigen::Ref<const Eigen::VectorXd>& g) const;
  // Feeds this frame's foot point to observed_travel_ and sets
  // travel_heading_ (rad, o_z) from it, or clears it (Options'
  // observed_travel_*).
  void ObserveTravel(const ImageEvidence& evidence, int steps);
  // The cost a heading (o_z, rad) pays for disagreeing with travel_heading_;
  // 0 without one.
  double TravelHeadingCost(double heading) const;
  // Turns some particles that disagree with travel_heading_ by more than
  // observed_travel_turn_beyond_deg towards it.
  void TurnTowardObservedTravel(int count);
  // Pose hypotheses under the silhouette, best (lowest cost) first; with
  // `prune_by_criteria`, only those whose head and feet pass criterion II are
  // rendered (a training pose in a guessed heading rarely has every limb
  // inside the silhouette, so criterion I would leave none).
  struct Hypothesis {
    double cost;  // the likelihood's
    int sample;   // column of the model's sample_g
    Eigen::Vector3d root, orientation;
    double travel_cost = 0;  // TravelHeadingCost of its heading: the rank's
    int view = 0;  // its heading's index times the search's depths + depth's
  };
  // Runs on the filter's active threads; the result does not depend on
  // their number (each candidate is scored alone, then sorted stably).
  // `views` (indexed as Hypothesis::view; empty: all) limits the headings and
  // depths searched.
  std::vector<Hypothesis> SearchSilhouette(const ImageEvidence& evidence,
                                           int sample_step, int headings,
                                           bool prune_by_criteria,
                                           const std::vector<char>& views = {});
  // Best first, as the weights will judge them (stable).
  static void RankHypotheses(std::vector<Hypothesis>* found);
  // Writes a hypothesis (with the model's typical velocity along its heading)
  // into a particle column, jittered by the filter's random stream.
  void SeedParticle(const Hypothesis& h, double jitter_mm, double jitter_rad,
                    Eigen::Ref<Eigen::VectorXd> particle);
  // Replaces the worst-explained particles by search hypotheses (cost[i]
  // follows).
  int Reseed(const ImageEvidence& evidence, Eigen::VectorXd* cost);
  void RunSwarm(const ImageEvidence& evidence, Eigen::VectorXd* cost,
                Estimate* est);
  // cost[i] = the bottom layer of joints[i] for every i in `which`, on
  // options_.threads threads.
  void EvaluateAll(const std::vector<int>& which,
                   const std::vector<Joints>& joints, const ImageEvidence& e,
                   Eigen::VectorXd* cost);

  Options options_;
  MotionModel model_;
  // The model's length of each limb (mm): the median over its training
  // samples, for LimbLengthsHold, in kBodyParts' order less the torso and
  // the head.
  std::array<double, kNumBodyParts - 2> limb_lengths_{};
  // 1 / sqrt(lambda) of each coefficient, and the training samples' g times
  // it (d x S), for NearATrainingPose.
  Eigen::VectorXd whitening_;
  Eigen::MatrixXd whitened_samples_;
  std::unique_ptr<Likelihood> likelihood_;
  TravelPull travel_pull_;  // from the options, in radians
  SilhouetteTravel observed_travel_;
  // The heading (o_z, rad) that the silhouette's travel implies this frame.
  std::optional<double> travel_heading_;
  Rng rng_;
  Eigen::MatrixXd particles_;          // rows: 8 + 2d, cols: this step's N
  Eigen::VectorXd weights_;            // normalised
  std::vector<RenderedBody> scratch_;  // one per team member
  std::unique_ptr<ThreadTeam> team_;
  int active_threads_ = 1;
  int particle_cap_ = 0;      // at most num_particles
  double min_survivors_fraction_ = 0;  // Options' until SetMinSurvivorsFraction
  int next_count_ = 0;        // particles of the next step (adaptive)
  uint64_t steps_taken_ = 0;  // labels the particles' random streams
  // Per-step working sets, kept so that a step allocates nothing.
  std::vector<Rng> particle_rngs_;
  Eigen::MatrixXd parents_;
  std::vector<Joints> joints_;
  std::vector<char> alive_;  // 0 pruned, 1 alive, 2 alive since this round
  std::vector<Eigen::VectorXd> candidates_;  // one per team member
  std::vector<int> resampled_from_;  // this step's systematic resampling
  std::vector<int> ancestors_;       // see ancestors()
  bool initialised_ = false;
  double reseed_fraction_ = 0;
  double ground_limit_mm_ = 0;  // of the pelvis's horizontal camera distance
  Eigen::Vector2d camera_xy_ = Eigen::Vector2d::Zero();  // world mm
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_PARTICLE_FILTER_H_
