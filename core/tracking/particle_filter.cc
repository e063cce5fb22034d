#include "core/tracking/particle_filter.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "absl/strings/str_cat.h"
#include "core/tracking/kld_sampling.h"

namespace posestream::core {
namespace {
// The limbs (thighs, shins, upper arms, forearms): every body part but the
// torso and the head, which kBodyParts lists first.
static_assert(kBodyParts[0].distal == kThorax && kBodyParts[1].distal == kHead);
constexpr std::span<const BodyPartJoints> kLimbParts(kBodyParts.data() + 2,
                                                     kBodyParts.size() - 2);

// The median over the model's training samples (a valid model has at least
// one) of each of kLimbParts' lengths, mm.
std::array<double, kNumBodyParts - 2> MedianLimbLengths(
    const MotionModel& model) {
  std::array<std::vector<double>, kLimbParts.size()> lengths;
  for (Eigen::Index s = 0; s < model.sample_g.cols(); ++s) {
    const LocalJoints local = model.Reconstruct(model.sample_g.col(s));
    for (std::size_t b = 0; b < kLimbParts.size(); ++b) {
      // Body-frame columns start at the thorax: joint j is column j - 1.
      lengths[b].push_back((local.col(kLimbParts[b].proximal - 1) -
                            local.col(kLimbParts[b].distal - 1))
                               .norm());
    }
  }
  std::array<double, kNumBodyParts - 2> median{};
  for (std::size_t b = 0; b < kLimbParts.size(); ++b) {
    std::vector<double>& l = lengths[b];
    if (l.empty()) continue;
    std::nth_element(l.begin(), l.begin() + l.size() / 2, l.end());
    median[b] = l[l.size() / 2];
  }
  return median;
}

// Rows of a particle column.
constexpr int kRx = 0, kRy = 1, kRz = 2, kPrevX = 3, kPrevY = 4, kOx = 5,
              kOy = 6, kOz = 7, kG = 8;
// How far (mm) the pelvis may leave its training height range: another subject
// or shoes change it a little.
constexpr double kPelvisSlack = 30;
constexpr double kRadPerDeg = std::numbers::pi / 180;
// The spread (rad) of a heading turned to the silhouette's travel: about the
// travel's own error at the median is left to the image to settle.
constexpr double kTurnSpreadRad = 10 * kRadPerDeg;
// The silhouette search's pelvis positions along the view, from the foot
// point on the floor (mm): the feet are in front of the pelvis as seen from
// the camera.
constexpr std::array<double, 5> kSearchOffsets = {-300.0, -150.0, 0.0, 150.0,
                                                  300.0};
constexpr int kSearchDepths = static_cast<int>(kSearchOffsets.size());
// The auto-initialisation's headings, and the views (heading and depth) where
// its coarse pass stands best that its fine pass searches with every pose.
constexpr int kInitHeadings = 16;
constexpr int kInitRefinedViews = 8;

}  // namespace

absl::StatusOr<Algorithm> ParseAlgorithm(const std::string& name) {
  if (name == "icpf") return Algorithm::kIcpf;
  if (name == "condensation") return Algorithm::kCondensation;
  if (name == "apsopf") return Algorithm::kApsopf;
  return absl::InvalidArgumentError(absl::StrCat(
      "unknown algorithm '", name, "' (icpf, condensation, apsopf)"));
}

const char* AlgorithmName(Algorithm a) {
  switch (a) {
    case Algorithm::kIcpf:
      return "icpf";
    case Algorithm::kCondensation:
      return "condensation";
    case Algorithm::kApsopf:
      return "apsopf";
  }
  return "?";
}

absl::Status ParticleFilter::Options::Validate() const {
  if (num_particles < 1 || num_particles > 100000)
    return absl::InvalidArgumentError("num_particles must be in 1..100000");
  if (!(min_survivors_fraction >= 0 && min_survivors_fraction <= 1)) {
    return absl::InvalidArgumentError(
        "min_survivors_fraction must be in [0, 1]");
  }
  if (!(fallback_below_fraction >= 0 && fallback_below_fraction <= 1))
    return absl::InvalidArgumentError(
        "fallback_below_fraction must be in [0, 1]");
  if (max_extra_rounds < 0 || max_extra_rounds > 50)
    return absl::InvalidArgumentError("max_extra_rounds must be in 0..50");
  if (!(diffusion_scale > 0 && diffusion_scale <= 100))
    return absl::InvalidArgumentError("diffusion_scale must be in (0, 100]");
  if (!(pose_velocity_kept >= 0 && pose_velocity_kept <= 1))
    return absl::InvalidArgumentError("pose_velocity_kept must be in [0, 1]");
  if (!(pose_diffusion_scale > 0 && pose_diffusion_scale <= 100))
    return absl::InvalidArgumentError(
        "pose_diffusion_scale must be in (0, 100]");
  if (!(heading_follows_travel >= 0 && heading_follows_travel <= 1))
    return absl::InvalidArgumentError(
        "heading_follows_travel must be in [0, 1]");
  if (!(heading_travel_dead_zone_deg >= 0 &&
        heading_travel_dead_zone_deg <= 180))
    return absl::InvalidArgumentError(
        "heading_travel_dead_zone_deg must be in [0, 180]");
  if (!(tilt_diffusion_scale >= 0 && tilt_diffusion_scale <= 100))
    return absl::InvalidArgumentError(
        "tilt_diffusion_scale must be in [0, 100]");
  if (threads < 1 || threads > 64)
    return absl::InvalidArgumentError("threads must be in 1..64");
  if (pso_iterations < 0 || pso_iterations > 20)
    return absl::InvalidArgumentError("pso_iterations must be in 0..20");
  if (!(training_pose_radius >= 0 && training_pose_radius <= 100))
    return absl::InvalidArgumentError(
        "training_pose_radius must be in [0, 100]");
  if (!(limb_length_tolerance >= 0 && limb_length_tolerance <= 10))
    return absl::InvalidArgumentError(
        "limb_length_tolerance must be in [0, 10]");
  if (!(ground_slack_mm >= 0 && ground_slack_mm <= 10000))
    return absl::InvalidArgumentError("ground_slack_mm must be in 0..10000");
  if (!(pelvis_offset_margin >= 0 && pelvis_offset_margin <= 100))
    return absl::InvalidArgumentError("pelvis_offset_margin must be in 0..100");
  if (observed_travel.window_frames < 0 || observed_travel.window_frames > 600 ||
      observed_travel.min_points < 2 ||
      !(observed_travel.max_jump_mm_per_frame > 0) ||
      !(observed_travel.min_speed_mm_per_frame >= 0) ||
      !(observed_travel_free_deg >= 0 && observed_travel_free_deg <= 180) ||
      !(observed_travel_sigma_deg > 0 && observed_travel_sigma_deg <= 180) ||
      !(observed_travel_turn_share >= 0 && observed_travel_turn_share <= 1) ||
      !(observed_travel_turn_beyond_deg >= 0 &&
        observed_travel_turn_beyond_deg <= 180)) {
    return absl::InvalidArgumentError(
        "observed travel: window_frames must be in 0..600, min_points at "
        "least 2, max_jump_mm_per_frame above 0, min_speed_mm_per_frame at "
        "least 0, free_deg in [0, 180], sigma_deg in (0, 180], turn_share in "
        "[0, 1] and turn_beyond_deg in [0, 180]");
  }
  if (reseed_samples < 1 || reseed_samples > 1000 || reseed_headings < 1 ||
      reseed_headings > 64) {
    return absl::InvalidArgumentError(
        "reseed_samples must be in 1..1000 and reseed_headings in 1..64");
  }
  if (adaptive.min_particles < 1 ||
      !(adaptive.epsilon > 0 && adaptive.epsilon <= 1) ||
      !(adaptive.z >= 0 && adaptive.z <= 10) ||
      !(adaptive.root_bin_mm > 0 && adaptive.root_bin_mm <= 1e5) ||
      !(adaptive.heading_bin_rad > 0 && adaptive.heading_bin_rad <= 7) ||
      !(adaptive.g_bin_fraction >= 0 && adaptive.g_bin_fraction <= 10)) {
    return absl::InvalidArgumentError(
        "adaptive particles: min_particles must be at least 1, epsilon in (0, "
        "1], z in [0, 10], root_bin_mm in (0, 1e5], heading_bin_rad in (0, "
        "7] and g_bin_fraction in [0, 10]");
  }
  return likelihood.Validate();
}

absl::StatusOr<std::unique_ptr<ParticleFilter>> ParticleFilter::Create(
    const Options& options, const MotionModel& model, const Camera& camera,
    double render_scale) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = model.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<Likelihood>> lik =
      Likelihood::Create(options.likelihood, camera, model.shape,
                         model.joint_bounds, render_scale);
  if (!lik.ok()) return lik.status();
  return std::unique_ptr<ParticleFilter>(
      new ParticleFilter(options, model, std::move(*lik)));
}

ParticleFilter::ParticleFilter(const Options& options, const MotionModel& model,
                               std::unique_ptr<Likelihood> likelihood)
    : options_(options),
      model_(model),
      likelihood_(std::move(likelihood)),
      travel_pull_{options.heading_follows_travel,
                   options.heading_travel_dead_zone_deg * std::numbers::pi / 180,
                   Options::kMinTravelAgreement},
      observed_travel_(options.observed_travel),
      rng_(options.seed) {
  particles_.setZero(kG + 2 * model_.dims(), options_.num_particles);
  weights_.setConstant(options_.num_particles, 1.0 / options_.num_particles);
  scratch_.resize(options_.threads);
  team_ = std::make_unique<ThreadTeam>(options_.threads);
  active_threads_ = options_.threads;
  particle_cap_ = next_count_ = options_.num_particles;
  min_survivors_fraction_ = options_.min_survivors_fraction;
  particle_rngs_.assign(options_.num_particles, Rng(0));
  joints_.resize(options_.num_particles);
  alive_.resize(options_.num_particles);
  candidates_.resize(options_.threads);
  ancestors_.assign(options_.num_particles, -1);
  limb_lengths_ = MedianLimbLengths(model_);
  whitening_ = model_.eigenvalues.unaryExpr(
      [](double lambda) { return lambda > 0 ? 1 / std::sqrt(lambda) : 1.0; });
  whitened_samples_ = whitening_.asDiagonal() * model_.sample_g;
}

ParticleFilter::~ParticleFilter() = default;

FilterState ParticleFilter::ExportState() const {
  FilterState s;
  s.initialised = initialised_;
  s.steps_taken = steps_taken_;
  s.rng = rng_.SaveState();
  s.particles = particles_;
  s.weights = weights_;
  s.next_particles = next_count_;
  s.observed_travel = observed_travel_.state();
  return s;
}

absl::Status ParticleFilter::RestoreState(const FilterState& s) {
  const int max = options_.num_particles;
  if (s.particles.rows() != particles_.rows() || s.particles.cols() < 1 ||
      s.particles.cols() > max || s.weights.size() != s.particles.cols() ||
      s.next_particles < 0 || s.next_particles > max) {
    return absl::InvalidArgumentError(absl::StrCat(
        "filter state is ", s.particles.rows(), "x", s.particles.cols(),
        " with ", s.weights.size(), " weights (next ", s.next_particles,
        "); this filter has ", particles_.rows(), " rows and at most ", max,
        " particles"));
  }
  if (!s.particles.allFinite() || !s.weights.allFinite() ||
      (s.weights.array() < 0).any())
    return absl::InvalidArgumentError("filter state has invalid numbers");
  initialised_ = s.initialised;
  steps_taken_ = s.steps_taken;
  rng_.RestoreState(s.rng);
  particles_ = s.particles;
  weights_ = s.weights;
  next_count_ = s.next_particles > 0 ? s.next_particles
                                     : static_cast<int>(s.particles.cols());
  ancestors_.assign(s.particles.cols(), -1);
  observed_travel_.Restore(s.observed_travel);
  return absl::OkStatus();
}

void ParticleFilter::SetActiveThreads(int threads) {
  active_threads_ = std::clamp(threads, 1, options_.threads);
}

void ParticleFilter::SetParticleCap(int particles) {
  particle_cap_ = std::clamp(particles, 1, options_.num_particles);
}

void ParticleFilter::SetMinSurvivorsFraction(double fraction) {
  min_survivors_fraction_ = std::clamp(fraction, 0.0, 1.0);
}

Joints ParticleFilter::JointsOf(const Eigen::VectorXd& p) const {
  PoseState s;
  s.root = p.segment<3>(kRx);
  s.orientation = p.segment<3>(kOx);
  s.local = model_.Reconstruct(p.segment(kG, dims()));
  return JointsFromState(s);
}

absl::Status ParticleFilter::InitFromJoints(const Joints& world_joints) {
  absl::StatusOr<PoseState> s = StateFromJoints(world_joints);
  if (!s.ok()) return s.status();
  Eigen::VectorXd g = model_.Coefficients(s->local);
  model_.Clamp(&g);
  const Dynamics& dyn = model_.dynamics;
  const Eigen::Vector3d forward3 =
      RotationFromOrientation(s->orientation).col(1);
  const Eigen::Vector2d forward = forward3.head<2>().normalized();
  const int d = dims();
  const int n = particle_cap_;
  particles_.resize(particles_.rows(), n);
  for (int i = 0; i < n; ++i) {
    auto p = particles_.col(i);
    p.segment<3>(kRx) = s->root;
    const Eigen::Vector2d v =
        dyn.speed * forward +
        0.25 * dyn.speed * Eigen::Vector2d(rng_.Normal(), rng_.Normal());
    p(kPrevX) = s->root.x() - v.x();
    p(kPrevY) = s->root.y() - v.y();
    p.segment<3>(kOx) = s->orientation;
    p.segment(kG, d) = g;
    for (int k = 0; k < d; ++k)
      p(kG + d + k) = g[k] - dyn.g_velocity[k] * rng_.Normal();
  }
  weights_.setConstant(n, 1.0 / n);
  next_count_ = n;
  initialised_ = true;
  return absl::OkStatus();
}

std::vector<ParticleFilter::Hypothesis> ParticleFilter::SearchSilhouette(
    const ImageEvidence& e, int sample_step, int headings,
    bool prune_by_criteria, const std::vector<char>& views) {
  std::vector<Hypothesis> found;
  if (!e.has_person) return found;
  const Camera& camera = likelihood_->camera();
  const Eigen::Vector2d foot(e.bounds.x + 0.5 * e.bounds.width,
                             e.bounds.y + e.bounds.height - 1);
  const std::optional<Eigen::Vector3d> ground =
      camera.IntersectGround(foot, 0.0);
  if (!ground) return found;
  Eigen::Vector2d away = (ground->head<2>() - camera.centre().head<2>());
  away.normalize();
  const int samples = static_cast<int>(model_.sample_g.cols());
  const int poses = (samples + sample_step - 1) / sample_step;
  const int candidates = poses * headings * kSearchDepths;
  // Slot k holds candidate k's hypothesis when the criteria let it through;
  // the slots are read in order below, as one thread would have made them.
  std::vector<Hypothesis> slots(candidates);
  std::vector<char> scored(candidates, 0);
  team_->ForEach(candidates, active_threads_, [&](int member, int k) {
    const int view = k % (headings * kSearchDepths);
    if (!views.empty() && !views[view]) return;
    const int offset_index = view % kSearchDepths;
    const int h = view / kSearchDepths;
    const int s = (k / (headings * kSearchDepths)) * sample_step;
    Eigen::VectorXd p = Eigen::VectorXd::Zero(particles_.rows());
    p.segment<2>(kRx) = ground->head<2>() + kSearchOffsets[offset_index] * away;
    p(kRz) = model_.dynamics.pelvis_height;
    p.segment<2>(kOx) = model_.sample_tilt.col(s);
    p(kOz) = WrapAngle(2 * std::numbers::pi * h / headings);
    p.segment(kG, dims()) = model_.sample_g.col(s);
    const Joints joints = JointsOf(p);
    if (prune_by_criteria &&
        !likelihood_->PassesCriteria(joints, e, /*limbs_inside=*/false,
                                     /*head_and_foot=*/true))
      return;
    slots[k] = {likelihood_->Evaluate(joints, e, &scratch_[member]).cost,
                s,
                p.segment<3>(kRx),
                p.segment<3>(kOx),
                TravelHeadingCost(p(kOz)),
                view};
    scored[k] = 1;
  });
  for (int k = 0; k < candidates; ++k)
    if (scored[k]) found.push_back(slots[k]);
  RankHypotheses(&found);
  return found;
}

void ParticleFilter::RankHypotheses(std::vector<Hypothesis>* found) {
  // Ranked as the weights will judge them: a heading that disagrees with the
  // silhouette's travel pays for it here too.
  std::stable_sort(found->begin(), found->end(),
                   [](const Hypothesis& a, const Hypothesis& b) {
                     return a.cost + a.travel_cost < b.cost + b.travel_cost;
                   });
}

void ParticleFilter::SeedParticle(const Hypothesis& h, double jitter_mm,
                                  double jitter_rad,
                                  Eigen::Ref<Eigen::VectorXd> p) {
  const Dynamics& dyn = model_.dynamics;
  const int d = dims();
  // The height varies a quarter as much: the pelvis of a walker stays within a
  // few centimetres of its training height.
  p.segment<3>(kRx) =
      h.root + Eigen::Vector3d(jitter_mm * rng_.Normal(),
                               jitter_mm * rng_.Normal(),
                               0.25 * jitter_mm * rng_.Normal());
  p.segment<3>(kOx) =
      h.orientation + Eigen::Vector3d(0, 0, jitter_rad * rng_.Normal());
  const Eigen::Vector2d forward =
      RotationFromOrientation(p.segment<3>(kOx)).col(1).head<2>().normalized();
  p(kPrevX) = p(kRx) - dyn.speed * forward.x();
  p(kPrevY) = p(kRy) - dyn.speed * forward.y();
  p.segment(kG, d) = model_.sample_g.col(h.sample);
  for (int k = 0; k < d; ++k)
    p(kG + d + k) = p(kG + k) - dyn.g_velocity[k] * rng_.Normal();
}

absl::Status ParticleFilter::InitFromEvidence(const ImageEvidence& e) {
  if (!e.has_person)
    return absl::FailedPreconditionError(
        "auto-initialisation needs a silhouette in the first frame");
  const int samples = static_cast<int>(model_.sample_g.cols());
  const int sample_step = std::max(1, samples / 60);
  // Coarse to fine, a third of the renders of searching every pose in every
  // view (which a session's first answer waits for): every fourth pose in
  // every view, then every pose in the views where the best of those stand.
  const std::vector<Hypothesis> coarse =
      SearchSilhouette(e, 4 * sample_step, kInitHeadings,
                       /*prune_by_criteria=*/false);
  std::vector<char> refined(kInitHeadings * kSearchDepths, 0);
  int chosen = 0;
  for (const Hypothesis& h : coarse) {
    if (chosen == kInitRefinedViews) break;
    if (!refined[h.view]) {
      refined[h.view] = 1;
      ++chosen;
    }
  }
  std::vector<Hypothesis> candidates =
      chosen == 0 ? std::vector<Hypothesis>()
                  : SearchSilhouette(e, sample_step, kInitHeadings,
                                     /*prune_by_criteria=*/false, refined);
  for (const Hypothesis& h : coarse) {
    if (!refined[h.view]) candidates.push_back(h);
  }
  RankHypotheses(&candidates);
  if (candidates.empty())
    return absl::FailedPreconditionError(
        "the silhouette's foot point does not meet the floor");
  // Several hypotheses are kept (the tenth of the particle count that the
  // silhouette explains best), so that a heading or depth the first frame
  // cannot tell apart is decided by the frames that follow.
  const int n = particle_cap_;
  particles_.resize(particles_.rows(), n);
  const int keep =
      std::max(1, std::min<int>(n / 10, static_cast<int>(candidates.size())));
  for (int i = 0; i < n; ++i)
    SeedParticle(candidates[i % keep], 40, 0.1, particles_.col(i));
  weights_.setConstant(n, 1.0 / n);
  next_count_ = n;
  initialised_ = true;
  return absl::OkStatus();
}

void ParticleFilter::RequestReseed(double fraction) {
  reseed_fraction_ = std::clamp(fraction, 0.0, 1.0);
}

int ParticleFilter::Reseed(const ImageEvidence& e, Eigen::VectorXd* cost) {
  const int n = particle_count();
  const int count = static_cast<int>(std::lround(reseed_fraction_ * n));
  if (count == 0 || !e.has_person) return 0;
  const int samples = static_cast<int>(model_.sample_g.cols());
  const std::vector<Hypothesis> found = SearchSilhouette(
      e, std::max(1, samples / options_.reseed_samples),
      options_.reseed_headings,
      /*prune_by_criteria=*/options_.algorithm == Algorithm::kIcpf);
  if (found.empty()) return 0;
  // The particles the frame explains worst make room (pruned ones first).
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return (*cost)[a] > (*cost)[b]; });
  const int keep =
      std::min<int>(static_cast<int>(found.size()), std::max(1, count / 4));
  for (int k = 0; k < count; ++k) {
    const int i = order[k];
    const Hypothesis& h = found[k % keep];
    // The hypothesis itself once, then jittered copies around it: their
    // weights are their own likelihoods, so the frames that follow decide.
    SeedParticle(h, k < keep ? 0 : 40, k < keep ? 0 : 0.1, particles_.col(i));
    joints_[i] = JointsOf(particles_.col(i));
    (*cost)[i] = k < keep ? h.cost : likelihood_->Evaluate(joints_[i], e).cost;
    ancestors_[i] = -1;  // a new lineage
  }
  return count;
}

void ParticleFilter::ObserveTravel(const ImageEvidence& e, int steps) {
  travel_heading_.reset();
  if (options_.algorithm != Algorithm::kIcpf ||
      model_.dynamics.travel_heading_agreement < Options::kMinTravelAgreement)
    return;
  std::optional<Eigen::Vector2d> foot;
  if (e.has_person) {
    if (const auto floor = likelihood_->SilhouetteFootOnFloor(e))
      foot = floor->head<2>();
  }
  observed_travel_.Observe(steps, foot);
  if (const auto v = observed_travel_.Velocity()) {
    travel_heading_ =
        std::atan2(v->y(), v->x()) - model_.dynamics.travel_heading_offset;
  }
}

double ParticleFilter::TravelHeadingCost(double heading) const {
  if (!travel_heading_) return 0;
  const double off = std::abs(WrapAngle(*travel_heading_ - heading));
  const double beyond =
      std::max(0.0, off - options_.observed_travel_free_deg * kRadPerDeg) /
      (options_.observed_travel_sigma_deg * kRadPerDeg);
  return 0.5 * beyond * beyond;
}

void ParticleFilter::TurnTowardObservedTravel(int count) {
  if (!travel_heading_ || !(options_.observed_travel_turn_share > 0)) return;
  const double beyond = options_.observed_travel_turn_beyond_deg * kRadPerDeg;
  for (int i = 0; i < count; ++i) {
    if (std::abs(WrapAngle(*travel_heading_ - particles_(kOz, i))) > beyond &&
        rng_.Uniform() < options_.observed_travel_turn_share) {
      particles_(kOz, i) =
          WrapAngle(*travel_heading_ + kTurnSpreadRad * rng_.Normal());
    }
  }
}

void ParticleFilter::SetGroundLimit(const ImageEvidence& e) {
  ground_limit_mm_ = std::numeric_limits<double>::infinity();
  if (options_.algorithm != Algorithm::kIcpf || !options_.ground_constraint ||
      !e.has_person)
    return;
  // A box cut by the frame's bottom edge does not show the feet.
  const std::optional<Eigen::Vector3d> ground =
      likelihood_->SilhouetteFootOnFloor(e);
  if (!ground) return;
  camera_xy_ = likelihood_->camera().centre().head<2>();
  ground_limit_mm_ =
      (ground->head<2>() - camera_xy_).norm() + options_.ground_slack_mm;
}

bool ParticleFilter::WithinGroundLimit(const Eigen::VectorXd& p) const {
  return (p.segment<2>(kRx) - camera_xy_).squaredNorm() <=
         ground_limit_mm_ * ground_limit_mm_;
}

void ParticleFilter::Predict(Eigen::Ref<Eigen::VectorXd> p, Rng* rng) const {
  const Dynamics& dyn = model_.dynamics;
  const double s = options_.diffusion_scale;
  const int d = dims();
  for (int axis = 0; axis < 2; ++axis) {
    const double sigma = axis == 0 ? dyn.sigma_rx : dyn.sigma_ry;
    const double next =
        2 * p(kRx + axis) - p(kPrevX + axis) + s * sigma * rng->Normal();
    p(kPrevX + axis) = p(kRx + axis);
    p(kRx + axis) = next;
  }
  p(kRz) = std::clamp(p(kRz) + s * dyn.sigma_rz * rng->Normal(),
                      dyn.pelvis_height_min - kPelvisSlack,
                      dyn.pelvis_height_max + kPelvisSlack);
  // The tilts are drawn from their learned distribution of values, not
  // diffused from the last one: widening it widens the tilts themselves.
  const double t = options_.tilt_diffusion_scale;
  p(kOx) = dyn.mu_ox + t * dyn.sigma_ox * rng->Normal();
  p(kOy) = dyn.mu_oy + t * dyn.sigma_oy * rng->Normal();
  const double turn = TurnTowardTravel(
      p(kOz), Eigen::Vector2d(p(kRx) - p(kPrevX), p(kRy) - p(kPrevY)), dyn,
      travel_pull_);
  p(kOz) = WrapAngle(p(kOz) + dyn.mu_oz + turn +
                     s * dyn.sigma_oz * rng->Normal());
  const double keep = options_.pose_velocity_kept;
  const double pose_spread = options_.pose_diffusion_scale;
  for (int k = 0; k < d; ++k) {
    const double next = p(kG + k) + keep * (p(kG + k) - p(kG + d + k)) +
                        pose_spread * dyn.sigma_g[k] * rng->Normal();
    p(kG + d + k) = p(kG + k);
    p(kG + k) = std::clamp(next, -model_.g_bound[k], model_.g_bound[k]);
  }
}

LinearGaussianTransition ParticleFilter::SmoothingTransition() const {
  const Dynamics& dyn = model_.dynamics;
  const double s = options_.diffusion_scale;
  const int d = dims(), m = 4 + d;
  // A sigma of 0 (a coefficient that never moved in training) would make the
  // density a spike; a tiny floor keeps it finite.
  auto positive = [](double sigma) { return std::max(sigma, 1e-6); };
  LinearGaussianTransition t;
  t.predict = Eigen::MatrixXd::Zero(m, particles_.rows());
  t.offset = Eigen::VectorXd::Zero(m);
  t.sigma.resize(m);
  t.angle.assign(m, false);
  // x_t = x + keep (x - x_prev) + N(0, sigma^2), as Predict draws it.
  const auto velocity_kept = [&](int k, int row, int previous, double keep,
                                 double sigma) {
    t.rows.push_back(row);
    t.predict(k, row) = 1 + keep;
    t.predict(k, previous) = -keep;
    t.sigma[k] = positive(sigma);
  };
  velocity_kept(0, kRx, kPrevX, 1, s * dyn.sigma_rx);
  velocity_kept(1, kRy, kPrevY, 1, s * dyn.sigma_ry);
  t.rows.push_back(kRz);
  t.predict(2, kRz) = 1;
  t.sigma[2] = positive(s * dyn.sigma_rz);
  t.rows.push_back(kOz);
  t.predict(3, kOz) = 1;
  t.offset[3] = dyn.mu_oz;
  t.sigma[3] = positive(s * dyn.sigma_oz);
  t.angle[3] = true;
  for (int k = 0; k < d; ++k)
    velocity_kept(4 + k, kG + k, kG + d + k, options_.pose_velocity_kept,
                  options_.pose_diffusion_scale * dyn.sigma_g[k]);
  return t;
}

std::vector<int> SystematicResample(const Eigen::VectorXd& weights, double u0) {
  return SystematicResample(weights, static_cast<int>(weights.size()), u0);
}

std::vector<int> SystematicResample(const Eigen::VectorXd& weights, int count,
                                    double u0) {
  const int n = static_cast<int>(weights.size());
  std::vector<int> index(std::max(0, count));
  const double step = 1.0 / count;
  double u = u0, cumulative = n > 0 ? weights[0] : 0;
  int j = 0;
  for (int i = 0; i < count; ++i) {
    while (u > cumulative && j < n - 1) cumulative += weights[++j];
    index[i] = j;
    u += step;
  }
  return index;
}

void ParticleFilter::Resample(int count) {
  resampled_from_ = SystematicResample(weights_, count, rng_.Uniform() / count);
  ancestors_ = resampled_from_;
  const std::vector<int>& index = resampled_from_;
  Eigen::MatrixXd next(particles_.rows(), count);
  for (int i = 0; i < count; ++i) next.col(i) = particles_.col(index[i]);
  particles_.swap(next);
  weights_.setConstant(count, 1.0 / count);
}

int ParticleFilter::AdaptiveCount() const {
  const int n = particle_count();
  const Options::Adaptive& a = options_.adaptive;
  const int d = dims();
  OccupiedBins bins;
  std::vector<int64_t> cell(3 + d);
  int binned_axes = 3;
  for (int i = 0; i < n; ++i) {
    if (!alive_[i]) continue;
    const auto p = particles_.col(i);
    cell[0] = static_cast<int64_t>(std::floor(p(kRx) / a.root_bin_mm));
    cell[1] = static_cast<int64_t>(std::floor(p(kRy) / a.root_bin_mm));
    cell[2] = static_cast<int64_t>(
        std::floor((p(kOz) + std::numbers::pi) / a.heading_bin_rad));
    binned_axes = 3;
    if (a.g_bin_fraction > 0) {
      for (int k = 0; k < d; ++k) {
        const double width = a.g_bin_fraction * model_.g_bound[k];
        if (width > 0)
          cell[binned_axes++] =
              static_cast<int64_t>(std::floor(p(kG + k) / width));
      }
    }
    bins.Add(std::span<const int64_t>(cell.data(), binned_axes));
  }
  return KldSampleCount(bins.Count(), a.epsilon, a.z);
}

bool ParticleFilter::Balanced(const Joints& joints) const {
  const double bound =
      options_.pelvis_offset_margin * model_.max_pelvis_offset_mm;
  return bound <= 0 || PelvisOffsetFromFeet(joints) <= bound;
}

bool ParticleFilter::LimbLengthsHold(const Joints& joints) const {
  const double t = options_.limb_length_tolerance;
  if (t <= 0) return true;
  for (std::size_t b = 0; b < kLimbParts.size(); ++b) {
    const double l =
        (joints.col(kLimbParts[b].proximal) - joints.col(kLimbParts[b].distal))
            .norm();
    if (std::abs(l - limb_lengths_[b]) > t * limb_lengths_[b]) return false;
  }
  return true;
}

bool ParticleFilter::NearATrainingPose(
    const Eigen::Ref<const Eigen::VectorXd>& g) const {
  const double r = options_.training_pose_radius;
  if (r <= 0) return true;
  const Eigen::VectorXd w = whitening_.cwiseProduct(g);
  for (Eigen::Index s = 0; s < whitened_samples_.cols(); ++s) {
    if ((whitened_samples_.col(s) - w).squaredNorm() <= r * r) return true;
  }
  return false;
}

bool ParticleFilter::PassesCriteria(const Eigen::VectorXd& p,
                                    const ImageEvidence& e,
                                    Joints* joints) const {
  if (options_.algorithm != Algorithm::kIcpf) {
    *joints = JointsOf(p);
    return true;
  }
  if (!WithinGroundLimit(p)) return false;  // before the skeleton is built
  // The balance and criterion II read only the pelvis, the ankles and the
  // head, and on the hard walks they reject two thirds of the candidates
  // (docs/PERFORMANCE.md, session 15): those joints are built first, and the
  // rest of the skeleton only for the candidates that pass. The same numbers
  // as JointsOf, bit for bit.
  const Eigen::Vector3d root = p.segment<3>(kRx);
  const Eigen::Matrix3d rotation = RotationFromOrientation(p.segment<3>(kOx));
  const auto g = p.segment(kG, dims());
  joints->col(kPelvis) = root;
  for (const int j : {kLAnkle, kRAnkle, kHead})
    joints->col(j) = rotation * model_.ReconstructJoint(g, j) + root;
  if (!Balanced(*joints)) return false;
  Joints2d pixels;
  const bool head_and_foot = options_.joint_constraint;
  if (head_and_foot && !likelihood_->HeadAndFootPass(*joints, e, &pixels))
    return false;
  const LocalJoints local = model_.Reconstruct(g);
  for (int j = 1; j < kNumJoints; ++j) {
    if (j != kLAnkle && j != kRAnkle && j != kHead)
      joints->col(j) = rotation * local.col(j - 1) + root;
  }
  if (!LimbLengthsHold(*joints) || !NearATrainingPose(g)) return false;
  if (!options_.limb_constraint && !head_and_foot) return true;
  return likelihood_->RestPasses(*joints, e, options_.limb_constraint,
                                 head_and_foot, &pixels);
}

void ParticleFilter::RunSwarm(const ImageEvidence& e, Eigen::VectorXd* cost,
                              Estimate* est) {
  const int n = particle_count(), d = dims();
  const int moved = 3 + 3 + d;  // r, o and g move; the previous-frame rows stay
  auto pack = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd x(moved);
    x << p.segment<3>(kRx), p.segment<3>(kOx), p.segment(kG, d);
    return x;
  };
  std::vector<Eigen::VectorXd> x(n), v(n), best(n);
  for (int i = 0; i < n; ++i) {
    x[i] = best[i] = pack(particles_.col(i));
    v[i] = Eigen::VectorXd::Zero(moved);
  }
  Eigen::Index g_index;
  cost->minCoeff(&g_index);
  const Dynamics& dyn = model_.dynamics;
  Eigen::VectorXd spread(moved);
  spread << dyn.sigma_rx + 5, dyn.sigma_ry + 5, dyn.sigma_rz + 2, dyn.sigma_ox,
      dyn.sigma_oy, dyn.sigma_oz + 0.01, dyn.sigma_g * 2;
  for (int it = 0; it < options_.pso_iterations; ++it) {
    const double temperature = std::pow(0.5, it);  // the annealing schedule
    const Eigen::VectorXd global = best[g_index];
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < moved; ++k) {
        v[i][k] =
            options_.pso_inertia * v[i][k] +
            options_.pso_cognitive * rng_.Uniform() * (best[i][k] - x[i][k]) +
            options_.pso_social * rng_.Uniform() * (global[k] - x[i][k]) +
            temperature * spread[k] * rng_.Normal();
      }
      x[i] += v[i];
      for (int k = 0; k < d; ++k)
        x[i][6 + k] =
            std::clamp(x[i][6 + k], -model_.g_bound[k], model_.g_bound[k]);
      Eigen::VectorXd p = particles_.col(i);
      p.segment<3>(kRx) = x[i].segment<3>(0);
      p.segment<3>(kOx) = x[i].segment<3>(3);
      p.segment(kG, d) = x[i].segment(6, d);
      const double c = likelihood_->Evaluate(JointsOf(p), e).cost;
      ++est->particles_evaluated;
      if (c < (*cost)[i]) {
        (*cost)[i] = c;
        best[i] = x[i];
        particles_.col(i) = p;
      }
    }
    cost->minCoeff(&g_index);
  }
}

Estimate ParticleFilter::Step(const ImageEvidence& e, int steps) {
  Estimate est;
  if (!initialised_) return est;
  steps =
      std::max(0, steps);  // 0: weigh the current particles without predicting
  const int n = std::clamp(next_count_, 1, particle_cap_);
  SetGroundLimit(e);
  ObserveTravel(e, steps);
  Resample(n);
  TurnTowardObservedTravel(n);
  parents_ = particles_;
  // Each particle draws from its own stream, derived from the seed, the step
  // and its index, so the team's size cannot change any result.
  const uint64_t step_seed = Rng::Derive(options_.seed, ++steps_taken_);
  const int members = active_threads_;
  team_->ForEach(n, members, [&](int, int i) {
    particle_rngs_[i] = Rng(Rng::Derive(step_seed, i));
    for (int k = 0; k < steps; ++k)
      Predict(particles_.col(i), &particle_rngs_[i]);
    alive_[i] = PassesCriteria(particles_.col(i), e, &joints_[i]);
  });
  int survivors =
      static_cast<int>(std::count(alive_.begin(), alive_.begin() + n, 1));
  est.particles_pruned = n - survivors;
  const int wanted =
      static_cast<int>(std::ceil(min_survivors_fraction_ * n));
  // Re-draws: in each round every pruned particle tries one more prediction
  // from a random parent.
  std::vector<int> pruned;  // in index order
  for (int i = 0; i < n; ++i) {
    if (!alive_[i]) pruned.push_back(i);
  }
  while (survivors < wanted && est.extra_rounds < options_.max_extra_rounds) {
    ++est.extra_rounds;
    team_->ForEach(static_cast<int>(pruned.size()), members,
                   [&](int member, int k) {
                     const int i = pruned[k];
                     Eigen::VectorXd& candidate = candidates_[member];
                     Rng& rng = particle_rngs_[i];
                     const int parent = static_cast<int>(rng.Next() % n);
                     candidate = parents_.col(parent);
                     for (int s = 0; s < steps; ++s) Predict(candidate, &rng);
                     if (PassesCriteria(candidate, e, &joints_[i])) {
                       particles_.col(i) = candidate;
                       ancestors_[i] = resampled_from_[parent];
                       alive_[i] = 2;  // survived in this round
                     }
                   });
    // The survivors join; the rest stay pruned for the next round.
    std::size_t still_pruned = 0;
    for (const int i : pruned) {
      if (alive_[i] == 2) {
        alive_[i] = 1;
        ++survivors;
      } else {
        pruned[still_pruned++] = i;
      }
    }
    pruned.resize(still_pruned);
    est.particles_pruned += static_cast<int>(still_pruned);
  }
  const int enough = std::max(
      1, static_cast<int>(std::ceil(options_.fallback_below_fraction * n)));
  if (survivors < enough) {  // never let the criteria kill the track
    est.criteria_fallback = true;
    // The ground bound alone still holds where any particle meets it: the
    // true pose may fail criterion I (camouflage, occlusion), but it never
    // stands beyond the silhouette's foot point.
    // Nor does it stand with its pelvis off its feet. (Only ICPF prunes, so
    // only ICPF falls back.)
    int within = 0;
    for (int i = 0; i < n; ++i) {
      joints_[i] = JointsOf(particles_.col(i));
      alive_[i] =
          WithinGroundLimit(particles_.col(i)) && Balanced(joints_[i]);
      within += alive_[i];
    }
    if (within == 0) std::fill(alive_.begin(), alive_.begin() + n, 1);
  }
  Eigen::VectorXd cost =
      Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  std::vector<int> which;
  for (int i = 0; i < n; ++i) {
    if (alive_[i]) which.push_back(i);
  }
  EvaluateAll(which, joints_, e, &cost);
  est.particles_evaluated += static_cast<int>(which.size());
  // Decided on this step's predictions, before a re-seed replaces any; a
  // re-seed means the track is lost, and a search needs every particle.
  const Options::Adaptive& adaptive = options_.adaptive;
  next_count_ = particle_cap_;
  if (adaptive.enabled && reseed_fraction_ == 0) {
    next_count_ = std::clamp(AdaptiveCount(), adaptive.min_particles,
                             options_.num_particles);
  }
  if (options_.algorithm == Algorithm::kApsopf) RunSwarm(e, &cost, &est);
  est.particles_reseeded = Reseed(e, &cost);
  reseed_fraction_ = 0;
  if (travel_heading_) {
    for (int i = 0; i < n; ++i) cost[i] += TravelHeadingCost(particles_(kOz, i));
  }
  const double best = cost.minCoeff();
  for (int i = 0; i < n; ++i)
    weights_[i] = std::isfinite(cost[i]) ? std::exp(-(cost[i] - best)) : 0.0;
  weights_ /= weights_.sum();
  const Estimate summary = CurrentEstimate();
  est.state = summary.state;
  est.g = summary.g;
  est.joints = summary.joints;
  est.effective_sample_size = summary.effective_sample_size;
  est.particles_used = n;
  return est;
}

void ParticleFilter::EvaluateAll(const std::vector<int>& which,
                                 const std::vector<Joints>& joints,
                                 const ImageEvidence& e,
                                 Eigen::VectorXd* cost) {
  team_->ForEach(
      static_cast<int>(which.size()), active_threads_, [&](int member, int k) {
        const int i = which[k];
        (*cost)[i] =
            likelihood_->Evaluate(joints[i], e, &scratch_[member]).cost;
      });
}

Estimate ParticleFilter::CurrentEstimate() const {
  return EstimateOf(particles_, weights_);
}

Estimate ParticleFilter::EstimateOf(const Eigen::MatrixXd& particles,
                                    const Eigen::VectorXd& weights) const {
  Estimate est;
  const int d = dims();
  Eigen::VectorXd mean = particles * weights;
  double s = 0, c = 0;
  for (Eigen::Index i = 0; i < particles.cols(); ++i) {
    s += weights[i] * std::sin(particles(kOz, i));
    c += weights[i] * std::cos(particles(kOz, i));
  }
  mean(kOz) = std::atan2(s, c);
  est.g = mean.segment(kG, d);
  est.state.root = mean.segment<3>(kRx);
  est.state.orientation = mean.segment<3>(kOx);
  est.state.local = model_.Reconstruct(est.g);
  est.joints = JointsFromState(est.state);
  est.effective_sample_size = 1.0 / weights.squaredNorm();
  est.particles_used = static_cast<int>(particles.cols());
  return est;
}

}  // namespace posestream::core
